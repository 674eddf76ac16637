#!/usr/bin/env node
// How fast a report opens: each REPORT.html (written by `screen ... --report`) is
// opened RUNS times in headless Chromium (Debian's /usr/bin/chromium, a fresh browser
// and empty profile per run, network off) and the page's own marks are read:
//   first_chart  performance.mark 'mountscreen:first-chart' (first vegaEmbed resolved)
//   histograms   'mountscreen:histograms' (every histogram drawn)
//   all_charts   'mountscreen:all-charts' (every chart drawn; body[data-ready] set)
// all in ms from navigation start (performance.timeOrigin), with DOMContentLoaded,
// the wall time from page.goto until the page says it is ready, and the CPU time
// Chromium spent meanwhile, in all its processes and in the renderer's main thread
// (from /proc: unlike the wall times it does not count waiting for a core, so it is a
// fair estimate of the open time on an idle machine when the machine is busy). Prints one line
// per report with the size, medians and ranges, and the load average before and after
// (the machine is shared: timings mean little without it).
// --interleave opens the reports in turn (A B A B ...) instead of each RUNS times in a
// row, so that an A/B comparison sees the same load on both sides.
// usage: node bench/report_open.mjs [--runs N] [--interleave] [--json] REPORT.html...
import {createRequire} from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {fileURLToPath, pathToFileURL} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../engine/report/web/package.json'));
const {chromium} = require('playwright-core');

const args = process.argv.slice(2);
let runs = 5;
let asJson = false, interleave = false;
const files = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--runs') runs = Number(args[++i]);
  else if (args[i] === '--json') asJson = true;
  else if (args[i] === '--interleave') interleave = true;
  else files.push(args[i]);
}
if (!files.length || !(runs > 0)) {
  console.error('usage: node bench/report_open.mjs [--runs N] [--interleave] [--json] REPORT.html...');
  process.exit(2);
}

// CPU time (utime + stime, ms) of the descendants of process `pid` (here: Chromium's
// processes) from Linux /proc: all their threads, and their renderers' main threads
// alone, which is the page's critical path: on an idle machine the
// wall time until the charts are drawn is about that.
function cpuMs(pid) {
  const tick = 1000 / 100;  // USER_HZ
  const stat = (file) => {
    const t = fs.readFileSync(file, 'utf8');
    const f = t.slice(t.lastIndexOf(')') + 2).split(' ');  // fields from 3 (state) on
    return {comm: t.slice(t.indexOf('(') + 1, t.lastIndexOf(')')), ppid: Number(f[1]), cpu: (Number(f[11]) + Number(f[12])) * tick};
  };
  const procs = [];
  for (const d of fs.readdirSync('/proc')) {
    if (!/^\d+$/.test(d)) continue;
    try { procs.push({pid: Number(d), ...stat(`/proc/${d}/stat`)}); } catch { /* gone meanwhile */ }
  }
  const tree = new Set([pid]);
  for (let grew = true; grew;) {
    grew = false;
    for (const p of procs) if (!tree.has(p.pid) && tree.has(p.ppid)) tree.add(p.pid), grew = true;
  }
  let all = 0, main = 0;
  for (const p of procs) {
    if (!tree.has(p.pid) || p.pid === pid) continue;
    all += p.cpu;
    try {  // a renderer's main thread is the thread whose id is the process id
      if (fs.readFileSync(`/proc/${p.pid}/cmdline`, 'utf8').includes('--type=renderer')) {
        main += stat(`/proc/${p.pid}/task/${p.pid}/stat`).cpu;
      }
    } catch { /* gone meanwhile */ }
  }
  return {all, main};
}

const load = () => os.loadavg().map((v) => v.toFixed(2)).join(' ');
const stats = (v) => {
  const s = [...v].sort((a, b) => a - b);
  return {median: s[Math.floor(s.length / 2)], min: s[0], max: s[s.length - 1]};
};

async function openOnce(file) {
  const browser = await chromium.launch({
    executablePath: process.env.MOUNTSCREEN_CHROMIUM ?? '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
           '--disable-component-update', '--disable-sync', '--no-first-run'],
  });
  try {
    const context = await browser.newContext({offline: true, viewport: {width: 1280, height: 900}});
    const page = await context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    const cpu0 = cpuMs(process.pid);
    const t0 = Date.now();
    await page.goto(pathToFileURL(file).href);
    await page.waitForFunction(() => document.body.dataset.ready, null, {timeout: 60000});
    const wall = Date.now() - t0;
    const t = await page.evaluate(() => {
      const mark = (n) => performance.getEntriesByName('mountscreen:' + n)[0]?.startTime ?? null;
      const nav = performance.getEntriesByType('navigation')[0];
      return {ready: document.body.dataset.ready, dom_content_loaded: nav ? nav.domContentLoadedEventEnd : null,
              first_chart: mark('first-chart'), histograms: mark('histograms'), all_charts: mark('all-charts')};
    });
    const cpu1 = cpuMs(process.pid);
    t.cpu = cpu1.all - cpu0.all;
    t.main_cpu = cpu1.main - cpu0.main;
    if (t.ready !== '1' || errors.length) throw new Error(`${file}: not rendered (${t.ready}) ${errors.join('; ')}`);
    return {...t, wall};
  } finally {
    await browser.close();
  }
}

const results = [];
const samplesOf = new Map(files.map((f) => [f, []]));
const loadBefore = new Map();
if (interleave) {
  for (const f of files) loadBefore.set(f, load());
  for (let r = 0; r < runs; r++) for (const f of files) samplesOf.get(f).push(await openOnce(f));
}
for (const file of files) {
  const before = loadBefore.get(file) ?? load();
  const samples = samplesOf.get(file);
  if (!interleave) for (let r = 0; r < runs; r++) samples.push(await openOnce(file));
  const keys = ['dom_content_loaded', 'first_chart', 'histograms', 'all_charts', 'wall', 'cpu', 'main_cpu'];
  const out = {report: file, bytes: fs.statSync(file).size, runs, load_before: before, load_after: load()};
  for (const k of keys) out[k] = stats(samples.map((s) => s[k]));
  results.push(out);
  if (!asJson) {
    const f = (k) => `${out[k].median.toFixed(0)} ms (${out[k].min.toFixed(0)}–${out[k].max.toFixed(0)})`;
    console.log(`${path.basename(file)}: ${(out.bytes / 1e6).toFixed(2)} MB; median of ${runs} cold opens (range): ` +
                `DOMContentLoaded ${f('dom_content_loaded')}, first chart ${f('first_chart')}, ` +
                `histograms ${f('histograms')}, all charts ${f('all_charts')}, goto→ready ${f('wall')}, ` +
                `CPU ${f('cpu')} (renderer main thread ${f('main_cpu')}); ` +
                `load average ${out.load_before} → ${out.load_after}`);
  }
}
if (asJson) console.log(JSON.stringify(results, null, 1));
