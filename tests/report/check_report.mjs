// Opens a report written by `screen ... --report` in headless Chromium (Debian's
// /usr/bin/chromium, driven by the pinned playwright-core) with the network off, and
// checks it as a person would look at it:
//   - no console error, no page error, no request leaving the file;
//   - every chart rendered, read from its Vega view's scenegraph: histograms as SVG
//     with the expected number of bars, the included and excluded bars adding up to
//     the JSON's n_included and n_excluded, threshold lines at the JSON's limit and
//     switch-over; scatterplots as an inked canvas with min(n_valid, budget) points
//     (when all are shown, as many included and excluded as the JSON says) and their
//     boundary lines;
//   - the charts' templates filled in: no Vega-Lite in the page (compiled at build
//     time), no unfilled placeholder in any text drawn, the metric as the histogram's
//     axis title and the scatterplot's legend title; a point's tooltip on hover: the
//     plotted columns, the metric and included/excluded;
//   - every number of the summary and requirement tables equal to `--format json`;
//   - a full-page screenshot saved beside the report, and the size and open time printed.
// usage: node check_report.mjs --screen EXE --out DIR --name NAME [--max-open-ms MS]
//          [--histograms N] [--scatterplots N] -- SCREEN-ARGS...
import {spawnSync} from 'node:child_process';
import {createRequire} from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import {fileURLToPath, pathToFileURL} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../../engine/report/web/package.json'));
const {chromium} = require('playwright-core');

const argv = process.argv.slice(2);
const dash = argv.indexOf('--');
const opts = {};
for (let i = 0; i < dash; i += 2) opts[argv[i].replace(/^--/, '')] = argv[i + 1];
const screenArgs = argv.slice(dash + 1);
const failures = [];
const fail = (m) => { failures.push(m); console.error('FAIL: ' + m); };

fs.mkdirSync(opts.out, {recursive: true});
const html = path.join(opts.out, opts.name + '.html');
const png = path.join(opts.out, opts.name + '.png');
fs.rmSync(html, {force: true});
const res = spawnSync(opts.screen, [...screenArgs, '--report', html, '--format', 'json'], {encoding: 'utf8', maxBuffer: 1 << 28});
if (res.status !== 0) {
  console.error(res.stderr);
  throw new Error(`screen exited with ${res.status}`);
}
const json = JSON.parse(res.stdout);
const sets = json.rule_sets ?? [json];
const size = fs.statSync(html).size;
const text = fs.readFileSync(html, 'utf8');
// Only the schema URL that Vega-Lite specs carry as a name (never fetched) may look like an address.
const markup = text.replace(/<script[^>]*>[\s\S]*?<\/script>/g, '');
const addresses = markup.match(/<(script|link|img|iframe)[^>]+(src|href)=/gi);
if (addresses) fail(`the report references external resources: ${addresses.slice(0, 3).join(' ')}`);

const browser = await chromium.launch({
  executablePath: process.env.MOUNTSCREEN_CHROMIUM ?? '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
         '--disable-sync', '--no-first-run'],
});
try {
  const context = await browser.newContext({offline: true, viewport: {width: 1280, height: 900}});
  const page = await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') fail(`console ${m.type()}: ${m.text()}`); });
  page.on('pageerror', (e) => fail(`page error: ${e.message}`));
  await page.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith('file:') || url.startsWith('data:') || url.startsWith('blob:')) return route.continue();
    fail(`network request: ${url}`);
    return route.abort();
  });
  const t0 = Date.now();
  await page.goto(pathToFileURL(html).href);
  await page.waitForFunction(() => document.body.dataset.ready, null, {timeout: 30000});
  const openMs = Date.now() - t0;
  const times = await page.evaluate(() => window.mountscreenReportTimes);
  const ready = await page.evaluate(() => document.body.dataset.ready);
  if (ready !== '1') fail(`charts did not render (ready=${ready})`);

  // What each chart drew, read from its Vega view's scenegraph (the items behind the
  // SVG elements or canvas pixels), plus the SVG elements and canvas pixels themselves.
  const charts = await page.evaluate(() => {
    const items = (id, marktype) => {
      const out = [];
      const walk = (mark) => {
        if (mark.marktype === marktype && mark.role === 'mark') out.push(...mark.items.map((it) => it.datum));
        if (mark.marktype === 'group') for (const g of mark.items) for (const m of g.items ?? []) walk(m);
      };
      walk(window.mountscreenViews[id].scenegraph().root);
      return out;
    };
    const inked = (c) => {  // pixels that are not the white background
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && (d[i] < 240 || d[i + 1] < 240 || d[i + 2] < 240)) n++;
      return n;
    };
    return {
      hist: [...document.querySelectorAll('.chart.histogram')].map((el) => {
        const bars = items(el.id, 'rect');
        const sum = (series) => bars.filter((b) => b.series === series).reduce((a, b) => a + b.count, 0);
        return {id: el.id, svg: !!el.querySelector('svg'), expected: Number(el.dataset.expectedBars),
                svg_bars: el.querySelectorAll('svg g.mark-rect path').length, bars: bars.length,
                included: sum('included'), excluded: sum('excluded'), all: sum('all setups'),
                thresholds: items(el.id, 'rule').map((r) => r.value),
                svg_rules: el.querySelectorAll('svg g.mark-rule.role-mark line').length};
      }),
      scatter: [...document.querySelectorAll('.chart.scatter')].map((el) => {
        const c = el.querySelector('canvas');
        const pts = items(el.id, 'symbol');
        return {id: el.id, set: Number(el.dataset.set), canvas: !!c, w: c ? c.width : 0, h: c ? c.height : 0,
                inked: c ? inked(c) : 0, points: pts.length,
                included: pts.filter((p) => p.setup === 'included').length,
                excluded: pts.filter((p) => p.setup === 'excluded').length,
                finite: pts.every((p) => Number.isFinite(p.x) && Number.isFinite(p.y) && Number.isFinite(p.v)),
                boundaries: Number(el.dataset.boundaries), boundary_points: items(el.id, 'line').length};
      }),
      menus: document.querySelectorAll('.vega-embed .vega-actions').length,
      // Every text Vega drew (titles, axis and legend titles, labels) by role: the
      // charts are templates filled in by the page, so a value it failed to fill would
      // show here.
      texts: Object.fromEntries([...document.querySelectorAll('.chart')].map((el) => {
        const out = [];
        const walk = (node) => {
          if (node.marktype === 'text') {
            for (const it of node.items) out.push({role: node.role, text: [].concat(it.text ?? '').join(' ')});
          }
          for (const it of node.items ?? []) for (const m of it.items ?? []) walk(m);
        };
        walk(window.mountscreenViews[el.id].scenegraph().root);
        return [el.id, out];
      })),
      vega_lite_in_page: typeof window.vegaLite !== 'undefined',
    };
  });
  // Expected values from the JSON report (--format json), not from the page.
  const close = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b));
  if (charts.hist.length !== Number(opts.histograms ?? sets.length)) fail(`${charts.hist.length} histograms, want ${opts.histograms ?? sets.length}`);
  charts.hist.forEach((h, i) => {
    const js = sets[i];
    if (!h.svg) fail(`${h.id}: no SVG`);
    if (!(h.expected > 0) || h.bars !== h.expected || h.svg_bars !== h.expected) {
      fail(`${h.id}: ${h.bars} bars in the scenegraph, ${h.svg_bars} in the SVG, ${h.expected} expected`);
    }
    if (h.included !== js.n_included) fail(`${h.id}: included bars add up to ${h.included}, JSON n_included ${js.n_included}`);
    if (h.excluded !== js.n_excluded) fail(`${h.id}: excluded bars add up to ${h.excluded}, JSON n_excluded ${js.n_excluded}`);
    if (h.all < js.n_valid || h.all > json.n_total) fail(`${h.id}: all-setups bars add up to ${h.all}`);
    const want = [json.limit?.value ?? js.limit.value, ...(js.switch_over.value === null ? [] : [js.switch_over.value])];
    if (h.thresholds.length !== want.length || !want.every((v, k) => close(h.thresholds[k], v)) || h.svg_rules !== want.length) {
      fail(`${h.id}: threshold lines at ${h.thresholds} (${h.svg_rules} in the SVG), JSON ${want}`);
    }
  });
  if (opts.scatterplots !== undefined && charts.scatter.length !== Number(opts.scatterplots)) {
    fail(`${charts.scatter.length} scatterplots, want ${opts.scatterplots}`);
  }
  const mp = screenArgs.indexOf('--report-max-points');
  const maxPoints = mp >= 0 ? Number(screenArgs[mp + 1]) : 20000;
  for (const s of charts.scatter) {
    const js = sets[s.set];
    if (!s.canvas || s.w < 100 || s.h < 100 || s.inked < 1000) fail(`${s.id}: no canvas drawn (${s.inked} inked pixels)`);
    // Every valid setup has both coordinates in these datasets, so the sample is the
    // whole valid set or exactly the budget; all shown: the counts are the JSON's.
    if (s.points !== Math.min(js.n_valid, maxPoints)) fail(`${s.id}: ${s.points} points, want min(${js.n_valid}, ${maxPoints})`);
    if (js.n_valid <= maxPoints && (s.included !== js.n_included || s.excluded !== js.n_excluded)) {
      fail(`${s.id}: ${s.included} included / ${s.excluded} excluded points, JSON ${js.n_included} / ${js.n_excluded}`);
    }
    if (!s.finite) fail(`${s.id}: a point without coordinates or metric`);
    if (s.boundaries > 0 && s.boundary_points < 2 * s.boundaries) fail(`${s.id}: ${s.boundary_points} boundary points drawn`);
  }
  if (charts.menus !== charts.hist.length + charts.scatter.length) fail(`${charts.menus} export menus`);
  // The charts are compiled from Vega-Lite at build time: the page carries no Vega-Lite,
  // and every placeholder of the templates is filled in.
  if (charts.vega_lite_in_page || /vega-lite\.min\.js/.test(text)) fail('the report inlines Vega-Lite');
  for (const [id, texts] of Object.entries(charts.texts)) {
    const set = sets[Number(id.startsWith('hist-') ? id.slice(5) : charts.scatter.find((c) => c.id === id).set)];
    const unfilled = texts.filter((t) => /@[a-z_]+@/.test(t.text));
    if (unfilled.length) fail(`${id}: unfilled template text ${JSON.stringify(unfilled)}`);
    const roles = (role) => texts.filter((t) => t.role === role).map((t) => t.text);
    if (!roles('title-text').some((t) => t.length > 0)) fail(`${id}: no title`);
    const metricTitle = id.startsWith('hist-') ? roles('axis-title') : roles('legend-title');
    if (!metricTitle.includes(set.metric)) fail(`${id}: no ${id.startsWith('hist-') ? 'axis' : 'legend'} title ${set.metric} (${metricTitle})`);
  }
  // A point's tooltip as a person sees it: the mouse over a point of each scatterplot
  // (the first few points, until one is not under a boundary or its label), the tooltip
  // element's rows read back: the two plotted columns (the axis titles), the metric and
  // included/excluded, the numbers to 5 significant digits.
  for (const c of charts.scatter) {
    const set = sets[c.set];
    const axes = charts.texts[c.id].filter((t) => t.role === 'axis-title').map((t) => t.text);
    await page.$eval('#' + c.id, (el) => el.scrollIntoView());
    let rows = null;
    for (let k = 0; k < 20 && !rows; k++) {
      const at = await page.evaluate(([id, k]) => {
        const view = window.mountscreenViews[id];
        let pts = null;
        const walk = (node) => {
          if (node.marktype === 'symbol' && node.role === 'mark' && !pts) pts = node.items;
          for (const it of node.items ?? []) for (const m of it.items ?? []) walk(m);
        };
        walk(view.scenegraph().root);
        const r = document.querySelector('#' + id + ' canvas').getBoundingClientRect();
        const [ox, oy] = view.origin();
        const p = pts[Math.floor(k * pts.length / 20)];
        return {x: r.left + ox + p.x, y: r.top + oy + p.y};
      }, [c.id, k]);
      await page.mouse.move(at.x, at.y);
      rows = await page.waitForFunction(() => {
        const el = document.getElementById('vg-tooltip-element');
        if (!el || !el.classList.contains('visible')) return null;
        const out = [...el.querySelectorAll('tr')].map((tr) => [tr.querySelector('.key')?.textContent, tr.querySelector('.value')?.textContent]);
        return out.length && out[out.length - 1][0] === 'setup' ? out : null;
      }, null, {timeout: 1000}).then((h) => h.jsonValue()).catch(() => null);
    }
    const keys = rows ? rows.map((r) => r[0]) : [];
    const want = [...axes.slice(0, 2).sort(), set.metric, 'setup'];
    // (d3-format writes a minus sign, U+2212, not a hyphen.)
    const digits = (v) => v.replace(/^[-\u2212]/, '').replace(/e.*$/, '').replace('.', '').replace(/^0+/, '');
    const numbers = rows ? rows.slice(0, 3).every((r) => /^[-\u2212]?[0-9.]+(e[-+][0-9]+)?$/.test(r[1]) && digits(r[1]).length <= 5) : false;
    if (!rows || [...keys.slice(0, 2)].sort().join() !== want.slice(0, 2).join() || keys[2] !== want[2] || keys[3] !== 'setup' ||
        !numbers || !['included', 'excluded'].includes(rows[3][1])) {
      fail(`${c.id}: point tooltip ${JSON.stringify(rows)}, want keys ${want}`);
    }
    await page.mouse.move(0, 0);
  }

  // Every table number against the JSON report.
  const cells = await page.evaluate(() => [...document.querySelectorAll('[data-key]')].map((el) => ({
    key: el.dataset.key, set: el.dataset.set === undefined ? null : Number(el.dataset.set), value: el.dataset.value})));
  const lookup = (obj, key) => key.split('.').reduce((o, k) => (o === undefined || o === null ? undefined : o[k]), obj);
  const alias = {'switch_over.value': 'switch_over.value'};
  let compared = 0;
  for (const c of cells) {
    const src = c.set === null ? json : sets[c.set];
    let want = lookup(src, alias[c.key] ?? c.key);
    if (c.key === 'limit.value' && c.set === null) want = json.limit?.value ?? sets[0].limit.value;
    if (c.key === 'n_total' && c.set === null) want = json.n_total;
    const got = c.value === 'null' ? null : Number(c.value);
    const same = (want === null || want === undefined) ? got === null
      : got !== null && Math.abs(got - want) <= 1e-12 * Math.max(1, Math.abs(want));
    if (!same) fail(`table ${c.key} (set ${c.set}): page ${c.value}, JSON ${want}`);
    compared++;
  }
  const perSet = 12 + 2 * sets[0].requirements.length;
  if (compared < perSet) fail(`only ${compared} table numbers found`);

  // Screenshots a person can look at: the top of the page, then each chart section.
  await page.screenshot({path: png, timeout: 110000});
  const shots = [png];
  for (const id of ['histograms', 'scatterplots']) {
    const el = await page.$('#' + id);
    const file = png.replace(/\.png$/, `-${id}.png`);
    if (el) { await el.screenshot({path: file, timeout: 110000}); shots.push(file); }
  }
  console.log(JSON.stringify({report: html, screenshots: shots, bytes: size, open_ms: openMs, page_times: times, compared, charts}));
  if (opts['max-open-ms'] && openMs > Number(opts['max-open-ms'])) fail(`opened in ${openMs} ms`);
  if (opts['max-bytes'] && size > Number(opts['max-bytes'])) fail(`${size} bytes`);
} finally {
  await browser.close();
}
if (failures.length) {
  console.error(`0 passed, ${failures.length} failed`);
  process.exit(1);
}
