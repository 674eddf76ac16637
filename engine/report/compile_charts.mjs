#!/usr/bin/env node
// Build step (engine/report/CMakeLists.txt): compiles the report's Vega-Lite chart
// templates (chart_specs.mjs) to Vega with the pinned vega-lite of web/node_modules and
// writes them as one JSON object {histogram, scatter} that the library embeds and the
// page instantiates. Compiling here instead of in the browser spares every report the
// parse of vega-lite.min.js and a compile per chart (docs/report.md, "Size and speed").
// Fails on any Vega-Lite warning, and when a placeholder of chart_specs.mjs did not
// survive the compile, so a template change cannot silently drop a value.
// usage: node compile_charts.mjs OUT.json
import {createRequire} from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import {fileURLToPath} from 'node:url';
import * as specs from './chart_specs.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, 'web/package.json'));
const vl = require('vega-lite');
const out = process.argv[2];
if (!out) {
  console.error('usage: node compile_charts.mjs OUT.json');
  process.exit(2);
}

const placeholders = (value) => new Set(JSON.stringify(value).match(/@[a-z_]+@/g) ?? []);
const problems = [];
const compiled = {};
for (const [name, spec] of Object.entries(specs)) {
  // Vega-Lite takes no placeholder for the width: compile a number, then put it back.
  const source = structuredClone(spec);
  const widthPlaceholder = source.width === '@width@';
  if (widthPlaceholder) source.width = 900;
  const logger = {
    level() { return this; },
    info() {}, debug() {},
    warn: (...m) => problems.push(`${name}: vega-lite warning: ${m.join(' ')}`),
    error: (...m) => problems.push(`${name}: vega-lite error: ${m.join(' ')}`),
  };
  const vg = vl.compile(source, {logger}).spec;
  if (widthPlaceholder) {
    if (vg.width !== 900) problems.push(`${name}: the compiled width is ${vg.width}, not the top-level number`);
    vg.width = '@width@';
  }
  // A scatterplot's point cloud (chart_specs.mjs): an image item whose picture is the
  // canvas mountscreenCloud returns. Vega-Lite has no channel for that, so its
  // expression comes in as the mark's url and moves to `image` here.
  if (name === 'scatter') {
    const marks = [];
    const walk = (m) => { if (m.name === 'cloud_marks') marks.push(m); for (const c of m.marks ?? []) walk(c); };
    walk(vg);
    const update = marks.length === 1 && marks[0].type === 'image' ? marks[0].encode?.update : null;
    if (!update || !/^mountscreenCloud\(/.test(update.url?.signal ?? '')) {
      problems.push(`${name}: no image mark cloud_marks whose url is mountscreenCloud(...)`);
    } else {
      update.image = update.url;
      delete update.url;
    }
  }
  const want = placeholders(spec), got = placeholders(vg);
  for (const p of want) if (!got.has(p)) problems.push(`${name}: placeholder ${p} lost in the compile`);
  compiled[name] = vg;
}
if (problems.length) {
  console.error(problems.join('\n'));
  process.exit(1);
}
// Embedded in a <script> element: no "</script" or "<!--" may appear in it; and ASCII
// only, as the libraries (ascii_scripts.mjs says why).
const text = JSON.stringify(compiled).replace(/[<\u0080-\uffff]/g, (c) => '\\u' + c.charCodeAt(0).toString(16).padStart(4, '0'));
fs.writeFileSync(out + '.tmp', text);
fs.renameSync(out + '.tmp', out);
