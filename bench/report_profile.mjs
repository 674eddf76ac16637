#!/usr/bin/env node
// Where a report's open time goes: opens REPORT.html once in headless Chromium (as
// bench/report_open.mjs does: fresh browser and profile, network off) with a Chromium
// trace running (timeline, V8 compile and GC events, the V8 sampling profiler), and
// prints for the renderer's main thread, from navigation start to the page's
// 'mountscreen:all-charts' mark:
//   - the self time of each trace event kind (HTML parsing, script compile, JS
//     execution, layout, paint, GC, ...), i.e. each event's time minus its children's;
//   - the JS profiler's self time by script (the inlined vega, vega-embed and the
//     page script, told apart by their line ranges in the file), by package of the
//     vega bundle (vega-scenegraph, vega-encode, d3-..., through the bundle's source
//     map in engine/report/web/node_modules) and by function, the top ones.
// usage: node bench/report_profile.mjs [--top N] [--trace OUT.json] [--from MARK] [--to MARK] REPORT.html
//   MOUNTSCREEN_CHROMIUM_ARGS='--flag ...' adds Chromium flags.
import {createRequire} from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {fileURLToPath, pathToFileURL} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../engine/report/web/package.json'));
const {chromium} = require('playwright-core');

const args = process.argv.slice(2);
const opt = (k, d) => { const i = args.indexOf(k); return i >= 0 ? args.splice(i, 2)[1] : d; };
const top = Number(opt('--top', 25));
// A window between two performance marks of the page (default: navigation start to
// mountscreen:all-charts), e.g. --from mountscreen:histograms.
const fromMark = opt('--from', null), toMark = opt('--to', 'mountscreen:all-charts');
const traceOut = opt('--trace', path.join(os.tmpdir(), 'mountscreen-report-trace.json'));
const file = args[0];
if (!file) {
  console.error('usage: node bench/report_profile.mjs [--top N] [--trace OUT.json] [--from MARK] [--to MARK] REPORT.html');
  process.exit(2);
}

// The line ranges of the inline scripts, to attribute profiler samples to a library
// (each starts with the "/* NAME */" comment report_page.cpp writes).
const html = fs.readFileSync(file, 'utf8');
const scripts = [];
{
  const re = /<script([^>]*)>(\/\* ([^*]+) \*\/)?/g;
  let m;
  while ((m = re.exec(html))) {
    const line = html.slice(0, m.index).split('\n').length - 1;  // 0-based, as V8 counts
    scripts.push({line, name: m[3] ?? (m[1].includes('json') ? 'model (JSON)' : 'page script')});
  }
}
const scriptOf = (line) => {
  let s = null;
  for (const c of scripts) if (c.line <= line) s = c;
  return s ?? {name: '?', line: 0};
};

// The source maps of the minified bundles: generated column (of their one long line)
// to the original file, decoded from the base64 VLQ mappings.
const web = path.join(here, '../engine/report/web/node_modules');
const sourceMaps = {};
for (const [name, file] of [['vega.min.js', 'vega/build/vega.min.js.map'], ['vega-embed.min.js', 'vega-embed/build/vega-embed.min.js.map']]) {
  try {
    const map = JSON.parse(fs.readFileSync(path.join(web, file), 'utf8'));
    const digits = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/';
    const cols = [], srcs = [], lines = [];
    let col = 0, src = 0, line = 0;
    for (const seg of map.mappings.split(';')[0].split(',')) {
      const v = [];
      let shift = 0, acc = 0;
      for (const ch of seg) {
        const d = digits.indexOf(ch);
        acc += (d & 31) << shift;
        if (d & 32) shift += 5;
        else v.push(acc & 1 ? -(acc >> 1) : acc >> 1), acc = 0, shift = 0;
      }
      col += v[0];
      if (v.length > 1) src += v[1], line += v[2];
      cols.push(col), srcs.push(src), lines.push(line);
    }
    // The page inlines the bundle with its non-ASCII characters as 6-character \u
    // escapes (engine/report/ascii_scripts.mjs): where they were, to map the page's
    // columns back to the bundle's.
    const text = fs.readFileSync(path.join(web, file.replace(/\.map$/, '')), 'utf8');
    const wide = [];
    for (let i = 0; i < text.length; i++) if (text.charCodeAt(i) > 127) wide.push(i);
    sourceMaps[name] = {cols, srcs, lines, sources: map.sources, wide};
  } catch { /* no map: by script only */ }
}
// The original place of a column of a bundle: {pkg, at: 'file.js:line'}, the package
// from a path such as ../../vega-scenegraph/build/x.js or
// ../../../node_modules/d3-format/src/locale.js.
const original = (script, pageCol) => {
  const m = sourceMaps[script];
  let col = pageCol;
  m.wide.forEach((p, i) => { if (p + 5 * i + 5 < pageCol) col -= 5; });
  let lo = 0, hi = m.cols.length - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (m.cols[mid] <= col) lo = mid; else hi = mid - 1; }
  const parts = m.sources[m.srcs[lo]].split('/').filter((p) => p !== '..' && p !== 'node_modules');
  const pkg = parts[0].startsWith('@') ? parts[0] + '/' + parts[1] : parts[0];
  return {pkg, at: `${parts[parts.length - 1]}:${m.lines[lo] + 1}`};
};

const browser = await chromium.launch({
  executablePath: process.env.MOUNTSCREEN_CHROMIUM ?? '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--no-first-run',
         ...(process.env.MOUNTSCREEN_CHROMIUM_ARGS ?? '').split(' ').filter(Boolean)],
});
let times;
try {
  const context = await browser.newContext({offline: true, viewport: {width: 1280, height: 900}});
  const page = await context.newPage();
  await browser.startTracing(page, {
    path: traceOut,
    categories: ['devtools.timeline', 'disabled-by-default-devtools.timeline', 'v8', 'v8.execute',
                 'disabled-by-default-v8.compile', 'disabled-by-default-v8.gc', 'disabled-by-default-v8.cpu_profiler',
                 'blink', 'blink.user_timing', 'loading', 'toplevel'],
  });
  await page.goto(pathToFileURL(file).href);
  await page.waitForFunction(() => document.body.dataset.ready, null, {timeout: 60000});
  times = await page.evaluate(() => window.mountscreenReportTimes);
  await browser.stopTracing();
} finally {
  await browser.close();
}

const events = JSON.parse(fs.readFileSync(traceOut, 'utf8')).traceEvents;
// The renderer main thread that ran the report: the CrRendererMain with the mark.
const names = new Map();
for (const e of events) if (e.ph === 'M' && e.name === 'thread_name') names.set(`${e.pid}:${e.tid}`, e.args.name);
const markEv = events.find((e) => e.name === toMark && e.ph !== 'M');
const nav = events.filter((e) => e.name === 'navigationStart' && (!markEv || e.pid === markEv.pid))
  .sort((a, b) => a.ts - b.ts).pop();
if (!markEv || !nav) throw new Error(`no ${toMark} mark or navigationStart in the trace`);
const pid = markEv.pid;
const tid = [...names].find(([k, v]) => v === 'CrRendererMain' && k.startsWith(pid + ':'))[0].split(':')[1];
const fromEv = fromMark && events.find((e) => e.name === fromMark && e.ph !== 'M' && e.pid === markEv.pid);
if (fromMark && !fromEv) throw new Error(`no mark ${fromMark} in the trace`);
const t0 = fromEv ? fromEv.ts : nav.ts, t1 = markEv.ts;
const main = events.filter((e) => String(e.tid) === tid && e.pid === pid && (e.ph === 'X' || e.ph === 'B' || e.ph === 'E'));

// Self time per event name: complete events nested by time on one thread.
const spans = [];
const open = [];
for (const e of main.sort((a, b) => a.ts - b.ts || (b.dur ?? 0) - (a.dur ?? 0))) {
  if (e.ph === 'X') spans.push({name: e.name, ts: e.ts, end: e.ts + (e.dur ?? 0)});
  else if (e.ph === 'B') open.push({name: e.name, ts: e.ts});
  else if (e.ph === 'E') { const b = open.pop(); if (b) spans.push({name: b.name, ts: b.ts, end: e.ts}); }
}
spans.sort((a, b) => a.ts - b.ts || b.end - a.end);
const self = new Map();
const stack = [];
const clip = (s) => Math.max(0, Math.min(s.end, t1) - Math.max(s.ts, t0));
for (const s of spans) {
  while (stack.length && stack[stack.length - 1].end <= s.ts) stack.pop();
  const parent = stack[stack.length - 1];
  const d = clip(s);
  self.set(s.name, (self.get(s.name) ?? 0) + d);
  if (parent) self.set(parent.name, (self.get(parent.name) ?? 0) - d);
  stack.push(s);
}
const busy = [...self.values()].reduce((a, b) => a + b, 0);

// The sampling profiler: self time by script and by function.
const nodes = new Map();
const samples = [];
for (const e of events) {
  if (e.pid !== pid || e.name !== 'ProfileChunk') continue;
  const c = e.args.data.cpuProfile ?? {};
  for (const n of c.nodes ?? []) nodes.set(n.id, n);
  let t = samples.length ? samples[samples.length - 1].ts : null;
  const deltas = e.args.data.timeDeltas ?? [];
  (c.samples ?? []).forEach((id, i) => {
    t = (t ?? 0) + deltas[i];
    samples.push({id, ts: t});
  });
}
const profStart = events.find((e) => e.pid === pid && e.name === 'Profile')?.args.data.startTime ?? 0;
const byScript = new Map(), byPackage = new Map(), byFn = new Map();
let total = 0;
for (let i = 0; i + 1 < samples.length; i++) {
  const ts = profStart + samples[i].ts;
  if (ts < t0 || ts > t1) continue;
  const dt = samples[i + 1].ts - samples[i].ts;
  const f = nodes.get(samples[i].id)?.callFrame ?? {functionName: '?'};
  const script = f.url && f.url.endsWith('.html') ? scriptOf(f.lineNumber) : null;
  // (The page's only WebAssembly is the point painter, engine/report/cloud.wat.)
  const where = script ? script.name : f.url?.startsWith('wasm://') ? 'point painter (WebAssembly)'
    : f.url ? path.basename(f.url) : f.functionName;
  byScript.set(where, (byScript.get(where) ?? 0) + dt);
  let key = `${f.functionName || '(anonymous)'} [${where}:${f.lineNumber}:${f.columnNumber}]`;
  if (script && sourceMaps[where] && f.lineNumber === script.line + 1) {
    const o = original(where, f.columnNumber);
    byPackage.set(o.pkg, (byPackage.get(o.pkg) ?? 0) + dt);
    key = `${f.functionName || '(anonymous)'} [${o.pkg} ${o.at}]`;
  }
  byFn.set(key, (byFn.get(key) ?? 0) + dt);
  total += dt;
}

const ms = (us) => (us / 1000).toFixed(0).padStart(6) + ' ms';
const pct = (v, of) => (100 * v / of).toFixed(1).padStart(5) + ' %';
console.log(`${path.basename(file)}: ${(fs.statSync(file).size / 1e6).toFixed(2)} MB; marks ${JSON.stringify(times)}`);
console.log(`${fromMark ?? 'navigation start'} → ${toMark}: ${ms(t1 - t0)}, main thread busy ${ms(busy)} (trace: ${traceOut})`);
// The other processes' threads, which share the cores with the page on a small machine.
{
  const pname = new Map();
  for (const e of events) if (e.ph === 'M' && e.name === 'process_name') pname.set(e.pid, e.args.name);
  const busyOf = new Map();
  for (const e of events) {
    if (e.ph !== 'X' || e.ts < t0 || e.ts > t1) continue;
    const k = `${pname.get(e.pid) ?? e.pid} / ${names.get(`${e.pid}:${e.tid}`) ?? e.tid}`;
    const b = busyOf.get(k) ?? {end: -1, cpu: 0};
    if (e.ts >= b.end) b.cpu += e.tdur ?? e.dur ?? 0, b.end = e.ts + (e.dur ?? 0);  // top-level events only
    busyOf.set(k, b);
  }
  console.log('\nthread time of the top-level events per thread, all processes:');
  for (const [k, v] of [...busyOf].sort((a, b) => b[1].cpu - a[1].cpu).slice(0, 8)) console.log(`${ms(v.cpu)}  ${k}`);
}
console.log('\nmain thread self time by trace event:');
for (const [k, v] of [...self].sort((a, b) => b[1] - a[1]).slice(0, top)) console.log(`${ms(v)} ${pct(v, busy)}  ${k}`);
console.log('\nJS profiler self time by script ((program) = native work outside JS, (idle) = waiting):');
for (const [k, v] of [...byScript].sort((a, b) => b[1] - a[1])) console.log(`${ms(v)} ${pct(v, total)}  ${k}`);
console.log('\nthe bundles\' self time by original package (source maps):');
for (const [k, v] of [...byPackage].sort((a, b) => b[1] - a[1]).slice(0, top)) console.log(`${ms(v)} ${pct(v, total)}  ${k}`);
console.log('\nby function:');
for (const [k, v] of [...byFn].sort((a, b) => b[1] - a[1]).slice(0, top)) console.log(`${ms(v)} ${pct(v, total)}  ${k}`);
