// Opens a report written by `screen ... --report` in headless Chromium (Debian's
// /usr/bin/chromium, driven by the pinned playwright-core) with the network off, and
// checks it as a person would look at it:
//   - no console error, no page error, no request leaving the file;
//   - every chart rendered, read from its Vega view's scenegraph: histograms as SVG
//     with the expected number of bars, the included and excluded bars adding up to
//     the JSON's n_included and n_excluded, threshold lines at the JSON's limit and
//     switch-over; scatterplots as an inked canvas with min(n_valid, budget) points
//     (when all are shown, as many included and excluded as the JSON says) in one
//     non-blank image of the plot's size, and their boundary lines;
//   - the charts' templates filled in: no Vega-Lite in the page (compiled at build
//     time), no unfilled placeholder in any text drawn, the metric as the histogram's
//     axis title and the scatterplot's legend title;
//   - the scatterplots' points, painted by the page as one image under Vega's axes:
//     a lone point's colour and shape in the image, on the page and in the PNG/SVG
//     exports, its tooltip under the mouse, and the picture after a zoom and a
//     legend selection (below);
//   - every number of the summary and requirement tables equal to `--format json`;
//   - a full-page screenshot saved beside the report, and the size and open time printed.
// usage: node check_report.mjs --screen EXE --out DIR --name NAME [--max-open-ms MS]
//          [--histograms N] [--scatterplots N] [--dpr N] [--no-wasm 1] -- SCREEN-ARGS...
import {spawnSync} from 'node:child_process';
import {createRequire} from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import {fileURLToPath, pathToFileURL} from 'node:url';
import {scatter as scatterSpec} from '../../engine/report/chart_specs.mjs';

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
  // --dpr 2: a high-density screen (the point image is painted in device pixels).
  const context = await browser.newContext({offline: true, viewport: {width: 1280, height: 900}, deviceScaleFactor: Number(opts.dpr ?? 1)});
  // --no-wasm: a browser without WebAssembly (the page's point painter falls back to JavaScript).
  if (opts['no-wasm'] === '1') await context.addInitScript(() => { delete window.WebAssembly; });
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
  // Helpers for the checks below: where Vega draws its scene on its canvas (its origin
  // plus its padding, as vega-view's offset() has it), and a canvas's pixels, read
  // from a copy (reading a chart's own canvas back makes Chromium warn).
  await page.evaluate(() => {
    window.sceneOrigin = (view) => { const [ox, oy] = view.origin(), p = view.padding(); return [ox + p.left, oy + p.top]; };
    window.pixelsOf = (c) => {
      const copy = document.createElement('canvas');
      copy.width = c.width, copy.height = c.height;
      const ctx = copy.getContext('2d', {willReadFrequently: true});
      ctx.drawImage(c, 0, 0);
      return ctx.getImageData(0, 0, c.width, c.height).data;
    };
  });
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
      const d = window.pixelsOf(c);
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
        // The points are one image item whose picture the page paints (its cloud); no
        // symbol is drawn per point.
        const cloud = window.mountscreenClouds[el.id];
        const images = [];
        const walk = (mark) => {
          if (mark.marktype === 'image' && mark.name === 'cloud_marks') images.push(...mark.items);
          if (mark.marktype === 'group') for (const g of mark.items) for (const m of g.items ?? []) walk(m);
        };
        walk(window.mountscreenViews[el.id].scenegraph().root);
        const picture = images.length === 1 ? images[0].image : null;
        let finite = true, included = 0;
        for (let i = 0; i < cloud.n; i++) {
          finite = finite && Number.isFinite(cloud.x(i)) && Number.isFinite(cloud.y(i)) && Number.isFinite(cloud.v(i));
          included += cloud.inc[i];
        }
        return {id: el.id, set: Number(el.dataset.set), canvas: !!c, w: c ? c.width : 0, h: c ? c.height : 0,
                inked: c ? inked(c) : 0, points: cloud.n, included, excluded: cloud.n - included, finite,
                symbols: items(el.id, 'symbol').length, images: images.length,
                picture: picture && picture.getContext ? {w: picture.width, h: picture.height, inked: inked(picture),
                                                          item_w: images[0].width, item_h: images[0].height} : null,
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
    if (s.images !== 1 || !s.picture || s.symbols !== 0) fail(`${s.id}: ${s.images} point images, ${s.symbols} symbols, picture ${JSON.stringify(s.picture)}`);
    else if (s.picture.item_w !== 520 || s.picture.item_h !== 400 || s.picture.w < 520 || s.picture.h < 400 ||
             s.picture.inked < Math.min(1000, 5 * s.points)) {
      fail(`${s.id}: the point image is blank or not the plot's size: ${JSON.stringify(s.picture)}`);
    }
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
  // The point cloud as a person sees it, in each scatterplot: a point of the sample
  // standing alone (no other point within 6 px, none of the boundary lines within
  // 8 px), included and, where there is one, excluded, is checked
  //   - in the chart's point image: its colour that of the chart's own colour scale
  //     for its metric, at the template's opacity; its ink covering about a circle's
  //     area when included and a cross's (larger) when excluded;
  //   - on the page's canvas, where Vega's scales put it: that colour over the white
  //     plot (so the image lies under the axes), and in the PNG and SVG exports the
  //     chart menu makes (Vega's toImageURL);
  //   - under the mouse: the tooltip lists the two plotted columns (the axis titles),
  //     the metric, 5 significant digits, and included/excluded, with that point's
  //     values; 4.5 px beside it there is no tooltip;
  //   - after a wheel zoom: the domain narrows, the image is painted again and the
  //     point is where the new scales put it; after a drag it follows the pointer;
  //     a double click restores the domain;
  //   - after a click on the legend's other entry: the point fades to the faded
  //     opacity, and comes back when the selection is cleared.
  // (A dense plot may have no lone point; every report must have one somewhere.)
  const setupOf = (inc) => (inc ? 'included' : 'excluded');
  const lone = [];
  for (const c of charts.scatter) {
    const set = sets[c.set];
    const axes = charts.texts[c.id].filter((t) => t.role === 'axis-title').map((t) => t.text);
    await page.$eval('#' + c.id, (el) => el.scrollIntoView());
    // Pixels: the point image's (straight RGBA, transparent background) and the page
    // canvas's, at a point's centre and around it; positions from Vega's own scales.
    const probe = (i) => page.evaluate(([id, i]) => {
      const view = window.mountscreenViews[id], cloud = window.mountscreenClouds[id];
      let image = null;
      const walk = (mark) => {
        if (mark.marktype === 'image' && mark.name === 'cloud_marks') image = mark.items[0];
        if (mark.marktype === 'group') for (const g of mark.items) for (const m of g.items ?? []) walk(m);
      };
      walk(view.scenegraph().root);
      const pic = image.image, k = pic.width / image.width;
      const x = view.scale('x')(cloud.x(i)), y = view.scale('y')(cloud.y(i));
      const d = window.pixelsOf(pic);
      const at = (u, v) => { const o = (Math.floor(v) * pic.width + Math.floor(u)) * 4; return [d[o], d[o + 1], d[o + 2], d[o + 3]]; };
      let area = 0;
      const centre = at(x * k, y * k);
      for (let v = -3.5; v <= 3.5; v += 1 / k) for (let u = -3.5; u <= 3.5; u += 1 / k) area += at((x + u) * k, (y + v) * k)[3];
      const canvas = document.querySelector('#' + id + ' canvas'), ratio = canvas.width / canvas.getBoundingClientRect().width;
      const [ox, oy] = sceneOrigin(view), box = canvas.getBoundingClientRect();
      const page = window.pixelsOf(canvas), po = (Math.floor((oy + y) * ratio) * canvas.width + Math.floor((ox + x) * ratio)) * 4;
      const px = page.slice(po, po + 4);
      const rgb = (css) => { const m = /rgba?\(([\d.]+), ?([\d.]+), ?([\d.]+)/.exec(css) ?? [];
                             const h = /^#(..)(..)(..)$/.exec(css) ?? [];
                             return m.length ? [+m[1], +m[2], +m[3]] : [parseInt(h[1], 16), parseInt(h[2], 16), parseInt(h[3], 16)]; };
      return {x, y, client: [box.left + ox + x, box.top + oy + y], centre, area: area / (centre[3] || 1) / (k * k), page: [...px],
              colour: rgb(view.scale('color')(cloud.v(i))), draws: cloud.draws, domain: view.scale('x').domain(),
              values: [cloud.x(i), cloud.y(i), cloud.v(i)], setup: cloud.inc[i]};
    }, [c.id, i]);
    // Alone: no other point within 6 px, no boundary vertex or segment within 8 px, 10 px inside the plot.
    const lonely = await page.evaluate((id) => {
      const view = window.mountscreenViews[id], cloud = window.mountscreenClouds[id];
      const sx = view.scale('x'), sy = view.scale('y'), n = cloud.n, X = new Float64Array(n), Y = new Float64Array(n);
      for (let i = 0; i < n; i++) X[i] = sx(cloud.x(i)), Y[i] = sy(cloud.y(i));
      const lines = {};
      const walk = (mark) => {
        if (mark.marktype === 'line') for (const it of mark.items) (lines[it.datum.key] ??= []).push([it.x, it.y]);
        if (mark.marktype === 'group') for (const g of mark.items) for (const m of g.items ?? []) walk(m);
      };
      walk(view.scenegraph().root);
      const seg = (px, py, [ax, ay], [bx, by]) => {
        const dx = bx - ax, dy = by - ay, t = Math.max(0, Math.min(1, ((px - ax) * dx + (py - ay) * dy) / ((dx * dx + dy * dy) || 1)));
        return Math.hypot(px - ax - t * dx, py - ay - t * dy);
      };
      const found = {};
      for (let i = n - 1; i >= 0 && (found[0] === undefined || found[1] === undefined); i--) {
        if (found[cloud.inc[i]] !== undefined || X[i] < 10 || X[i] > 510 || Y[i] < 10 || Y[i] > 390) continue;
        let alone = true;
        for (let j = 0; j < n && alone; j++) if (j !== i && Math.abs(X[j] - X[i]) < 6 && Math.abs(Y[j] - Y[i]) < 6) alone = false;
        for (const pts of Object.values(lines)) {
          for (let k = 0; k + 1 < pts.length && alone; k++) if (seg(X[i], Y[i], pts[k], pts[k + 1]) < 8) alone = false;
        }
        if (alone) found[cloud.inc[i]] = i;
      }
      return found;
    }, c.id);
    const close = (a, b, tol) => a.length === b.length && a.every((v, k) => Math.abs(v - b[k]) <= tol);
    const over = (colour, alpha) => colour.map((v) => alpha * v + (1 - alpha) * 255);
    const look = scatterSpec.usermeta.cloud;
    const checkPixels = (what, p, i) => {
      if (!close(p.centre.slice(0, 3), p.colour, 4) || Math.abs(p.centre[3] - 255 * look.opacity) > 4) {
        fail(`${c.id}: ${what}: point ${i} painted ${p.centre} in the point image, want ${p.colour} at opacity ${look.opacity}`);
      }
      // A circle of size 12 covers about 9.4 px^2, a cross of size 22 about 14.1.
      const [lo, hi] = p.setup ? [7, 12] : [12.5, 20];
      if (!(p.area >= lo && p.area <= hi)) fail(`${c.id}: ${what}: point ${i} (${setupOf(p.setup)}) inks ${p.area.toFixed(1)} px^2, want ${lo}-${hi}`);
      if (p.setup && !close(p.page.slice(0, 3), over(p.colour, look.opacity), 16)) {
        fail(`${c.id}: ${what}: the page shows ${p.page} at point ${i}, want ${over(p.colour, look.opacity).map(Math.round)}`);
      }
    };
    const tooltip = () => page.waitForFunction(() => {
      const el = document.getElementById('vg-tooltip-element');
      if (!el || !el.classList.contains('visible')) return null;
      const out = [...el.querySelectorAll('tr')].map((tr) => [tr.querySelector('.key')?.textContent, tr.querySelector('.value')?.textContent]);
      return out.length && out[out.length - 1][0] === 'setup' ? out : null;
    }, null, {timeout: 1500}).then((h) => h.jsonValue()).catch(() => null);
    const f5 = (v) => Number(v.toPrecision(5));
    const num = (t) => Number(t.replace('\u2212', '-'));
    const hover = async (what, p, i) => {
      await page.mouse.move(p.client[0], p.client[1]);
      const rows = await tooltip();
      const keys = rows ? rows.map((r) => r[0]) : [];
      // (d3-format writes a minus sign, U+2212, not a hyphen.)
      const digits = (v) => v.replace(/^[-\u2212]/, '').replace(/e.*$/, '').replace('.', '').replace(/^0+/, '');
      const want = [...p.values.map(f5), setupOf(p.setup)];
      if (!rows || [...keys.slice(0, 2)].sort().join() !== [...axes.slice(0, 2)].sort().join() || keys[2] !== set.metric ||
          keys[3] !== 'setup' || !rows.slice(0, 3).every((r) => digits(r[1]).length <= 5) ||
          !rows.slice(0, 3).every((r, k) => Math.abs(num(r[1]) - want[k]) <= 1e-9 * Math.abs(want[k])) ||
          rows[3][1] !== want[3]) {
        fail(`${c.id}: ${what}: tooltip over point ${i} ${JSON.stringify(rows)}, want ${axes} ${set.metric} setup = ${want}`);
      }
      await page.mouse.move(p.client[0] + 4.5, p.client[1]);
      await page.waitForTimeout(50);
      const none = await page.evaluate(() => !document.getElementById('vg-tooltip-element')?.classList.contains('visible'));
      if (!none) fail(`${c.id}: ${what}: a tooltip 4.5 px beside point ${i}, where no point is`);
      await page.mouse.move(0, 0);
    };
    const alone = Object.values(lonely);
    lone.push({id: c.id, points: lonely});
    for (const i of alone) {
      const p = await probe(i);
      checkPixels('as opened', p, i);
      await hover('as opened', p, i);
    }
    if (lonely[1] === undefined) continue;
    const i = lonely[1], before = await probe(i);
    // The exports of the chart menu: the point in the PNG, the image in the SVG.
    const exported = await page.evaluate(async ([id, x, y]) => {
      const view = window.mountscreenViews[id], [ox, oy] = sceneOrigin(view);
      const svg = await view.toSVG();  // what toImageURL('svg') puts in its blob
      const img = new Image();
      img.src = await view.toImageURL('png');
      await img.decode();
      const cv = document.createElement('canvas');
      cv.width = img.width, cv.height = img.height;
      const ctx = cv.getContext('2d', {willReadFrequently: true});
      ctx.drawImage(img, 0, 0);
      return {png: [...ctx.getImageData(Math.floor(ox + x), Math.floor(oy + y), 1, 1).data],
              svg: /<image[^>]+href="data:image\/png;base64,[A-Za-z0-9+/]{1000}/.test(svg)};
    }, [c.id, before.x, before.y]);
    if (!close(exported.png.slice(0, 3), over(before.colour, look.opacity), 16)) {
      fail(`${c.id}: the PNG export shows ${exported.png} at point ${i}, want ${over(before.colour, look.opacity).map(Math.round)}`);
    }
    if (!exported.svg) fail(`${c.id}: the SVG export has no point image`);
    // Zoom with the wheel at the plot's centre, then reset.
    const [ox, oy, bx, by] = await page.evaluate((id) => {
      const b = document.querySelector('#' + id + ' canvas').getBoundingClientRect();
      return [...sceneOrigin(window.mountscreenViews[id]), b.left, b.top];
    }, c.id);
    await page.mouse.move(bx + ox + 260, by + oy + 200);
    await page.mouse.wheel(0, -240);
    await page.waitForFunction(([id, n]) => window.mountscreenClouds[id].draws > n, [c.id, before.draws], {timeout: 3000}).catch(() => null);
    await page.waitForTimeout(100);
    const zoomed = await probe(i);
    const span = (d) => d[1] - d[0];
    if (!(span(zoomed.domain) < 0.9 * span(before.domain)) || zoomed.draws <= before.draws) {
      fail(`${c.id}: zoom: x domain ${before.domain} -> ${zoomed.domain}, painted ${before.draws} -> ${zoomed.draws} times`);
    } else if (zoomed.x > 10 && zoomed.x < 510 && zoomed.y > 10 && zoomed.y < 390) {
      if (Math.hypot(zoomed.x - before.x, zoomed.y - before.y) < 1) fail(`${c.id}: zoom: point ${i} did not move`);
      checkPixels('zoomed', zoomed, i);
    }
    await page.mouse.dblclick(bx + ox + 260, by + oy + 200);
    await page.waitForTimeout(100);
    // Drag 40 px to the right: the point follows, painted again; a double click resets.
    const unzoomed = await probe(i);
    await page.mouse.move(bx + ox + 200, by + oy + 200);
    await page.mouse.down();
    for (let k = 1; k <= 4; k++) await page.mouse.move(bx + ox + 200 + 10 * k, by + oy + 200);
    await page.mouse.up();
    await page.waitForTimeout(100);
    const panned = await probe(i);
    if (panned.draws <= unzoomed.draws || Math.abs(panned.x - unzoomed.x - 40) > 1 || Math.abs(panned.y - unzoomed.y) > 1) {
      fail(`${c.id}: drag: point ${i} moved from ${unzoomed.x},${unzoomed.y} to ${panned.x},${panned.y}, painted ${unzoomed.draws} -> ${panned.draws} times`);
    } else if (panned.x < 510) {
      checkPixels('dragged', panned, i);
    }
    await page.mouse.dblclick(bx + ox + 260, by + oy + 200);
    await page.waitForTimeout(100);
    const reset = await probe(i);
    if (!close(reset.domain, before.domain, 1e-9 * span(before.domain)) || !close(reset.centre, before.centre, 0)) {
      fail(`${c.id}: double click: x domain ${reset.domain}, want ${before.domain}; point ${i} ${reset.centre}, was ${before.centre}`);
    }
    await page.mouse.move(0, 0);
    // The legend selects one kind of setup: show only the excluded ones, then all again.
    const entry = await page.evaluate((id) => {
      const view = window.mountscreenViews[id], [ox, oy] = sceneOrigin(view), b = document.querySelector('#' + id + ' canvas').getBoundingClientRect();
      let at = null;
      const walk = (mark, dx, dy) => {
        if (mark.name === 'setup_legend_labels' || (mark.role === 'legend-label' && !at)) {
          for (const it of mark.items) if (it.text === 'excluded') at = [b.left + ox + dx + it.x + 10, b.top + oy + dy + it.y];
        }
        for (const g of mark.items ?? []) for (const m of g.items ?? []) walk(m, dx + (g.x || 0), dy + (g.y || 0));
      };
      walk(view.scenegraph().root, 0, 0);
      return at;
    }, c.id);
    if (!entry) {
      fail(`${c.id}: no legend entry 'excluded'`);
      continue;
    }
    await page.mouse.click(entry[0], entry[1]);
    await page.waitForTimeout(150);
    const picked = await probe(i);
    if (Math.abs(picked.centre[3] - 255 * look.faded) > 3) fail(`${c.id}: legend 'excluded': included point ${i} at alpha ${picked.centre[3]}, want ${255 * look.faded}`);
    // A click on no item (the canvas's bottom left corner) clears the selection.
    const corner = await page.evaluate((id) => { const b = document.querySelector('#' + id + ' canvas').getBoundingClientRect(); return [b.left + 3, b.bottom - 3]; }, c.id);
    await page.mouse.click(corner[0], corner[1]);
    await page.waitForTimeout(150);
    const cleared = await probe(i);
    if (!close(cleared.centre, before.centre, 0)) fail(`${c.id}: selection cleared: point ${i} ${cleared.centre}, was ${before.centre}`);
    await page.mouse.move(0, 0);
  }

  const painter = await page.evaluate(() => typeof WebAssembly === 'object' ? 'wasm' : 'script');
  if (painter !== (opts['no-wasm'] === '1' ? 'script' : 'wasm')) fail(`the page has ${painter} for the point painter`);
  if (charts.scatter.length && !lone.some((l) => l.points[1] !== undefined)) fail(`no lone included point in any scatterplot: ${JSON.stringify(lone)}`);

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
  console.log(JSON.stringify({report: html, screenshots: shots, bytes: size, open_ms: openMs, page_times: times, compared, lone, charts}));
  if (opts['max-open-ms'] && openMs > Number(opts['max-open-ms'])) fail(`opened in ${openMs} ms`);
  if (opts['max-bytes'] && size > Number(opts['max-bytes'])) fail(`${size} bytes`);
} finally {
  await browser.close();
}
if (failures.length) {
  console.error(`0 passed, ${failures.length} failed`);
  process.exit(1);
}
