#!/usr/bin/env node
// Build step (engine/report/CMakeLists.txt): assembles cloud.wat, the page's point
// cloud painter, with the pinned wabt of web/node_modules and writes its bytes as
// base64 (ASCII, no '<': the report carries it in a <script> element and the page
// script compiles it). Fails on any error of the text.
// usage: node compile_kernel.mjs OUT.b64
import {createRequire} from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, 'web/package.json'));
const out = process.argv[2];
if (!out) {
  console.error('usage: node compile_kernel.mjs OUT.b64');
  process.exit(2);
}
const wabt = await require('wabt')();
const source = path.join(here, 'cloud.wat');
const module = wabt.parseWat(source, fs.readFileSync(source, 'utf8'), {bulk_memory: true, sat_float_to_int: true});
module.resolveNames();
module.validate();
const {buffer} = module.toBinary({});
module.destroy();
fs.writeFileSync(out + '.tmp', Buffer.from(buffer).toString('base64'));
fs.renameSync(out + '.tmp', out);
