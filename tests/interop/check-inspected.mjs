#!/usr/bin/env node
// Usage: node check-inspected.mjs SCREEN FILE.parquet...
// For files of layouts our writer does not produce (hand-made ones in
// tests/data/parquet: RLE booleans, v2 pages with an empty compressed section, column
// chunks with key-value metadata), `SCREEN inspect` must say what DuckDB reads:
// the row groups, every column's count, NULL count, min and max (and true count for
// booleans) from `SCREEN inspect --json` against DuckDB SQL over the file, and each
// column chunk's key-value metadata from the text view against DuckDB's
// parquet_metadata (DuckDB shows a key without a value as an empty one).
import { execFileSync } from 'node:child_process';
import path from 'node:path';
import { duckQuery, duckRowGroups, duckSchema, finish } from './lib.mjs';

const [screen, ...files] = process.argv.slice(2);
if (!screen || files.length === 0) {
  process.stderr.write('usage: node check-inspected.mjs SCREEN FILE.parquet...\n');
  process.exit(2);
}
const lit = (s) => `'${String(s).replace(/'/g, "''")}'`;
const ident = (s) => `"${String(s).replace(/"/g, '""')}"`;

// A DuckDB aggregate as the summary writes it (integers as strings, floats as numbers).
function asSummary(v, type) {
  if (v === null || v === undefined) return null;
  if (type === 'BOOLEAN') return Boolean(v);
  if (type === 'INT32' || type === 'INT64') return BigInt(v).toString();
  return Number(v);
}

async function checkCounts(file, summary, problems) {
  const schema = await duckSchema(file);
  for (const c of schema) {
    const ours = summary.columns.find((x) => x.name === c.name);
    if (!ours) {
      problems.push(`${c.name}: not in the summary`);
      continue;
    }
    const col = ident(c.name);
    const bool = c.type === 'BOOLEAN';
    const [d] = await duckQuery(`SELECT count(${col}) AS n, count(*) - count(${col}) AS nulls, min(${col}) AS lo, max(${col}) AS hi${bool ? `, count(*) FILTER (WHERE ${col}) AS t` : ''} FROM read_parquet(${lit(file)})`);
    const want = { count: Number(d.n), null_count: Number(d.nulls), min: asSummary(d.lo, c.type), max: asSummary(d.hi, c.type) };
    if (bool) want.true_count = Number(d.t);
    for (const [k, v] of Object.entries(want)) {
      if (JSON.stringify(ours[k]) !== JSON.stringify(v)) problems.push(`${c.name}.${k}: inspect ${JSON.stringify(ours[k])}, DuckDB ${JSON.stringify(v)}`);
    }
  }
}

// The "metadata: KEY = VALUE" lines under each column of the text view.
function textMetadata(text) {
  const out = {};
  let column = null;
  for (const line of text.split('\n')) {
    const head = /^ {2}(\S+)\s+\S+\s+(nullable|required)/.exec(line);
    if (head) column = head[1];
    const kv = /^\s+metadata: (.*?) = (.*)$/.exec(line);
    if (kv && column) (out[column] ??= []).push([kv[1], kv[2]]);
  }
  return out;
}

async function checkChunkMetadata(file, text, problems) {
  const rows = await duckQuery(`SELECT path_in_schema AS name, list_transform(map_entries(key_value_metadata), e -> [decode(e.key), decode(e.value)]) AS kv FROM parquet_metadata(${lit(file)}) ORDER BY row_group_id, column_id`);
  const want = {};
  for (const r of rows) {
    for (const [k, v] of r.kv ?? []) {
      const list = (want[r.name] ??= []);
      if (!list.some(([a, b]) => a === k && b === v)) list.push([k, v]);
    }
  }
  const got = textMetadata(text);
  for (const name of new Set([...Object.keys(want), ...Object.keys(got)])) {
    const w = want[name] ?? [], g = got[name] ?? [];
    const same = w.length === g.length && w.every(([k, v], i) => g[i][0] === k && (g[i][1] === v || (v === '' && g[i][1] === '(null)')));
    if (!same) problems.push(`${name}: chunk metadata ${JSON.stringify(g)}, DuckDB ${JSON.stringify(w)}`);
  }
  return Object.values(want).reduce((n, l) => n + l.length, 0);
}

let passed = 0, failed = 0;
for (const file of files) {
  const problems = [];
  let pairs = 0;
  try {
    const summary = JSON.parse(execFileSync(screen, ['inspect', file, '--json'], { encoding: 'utf8' }));
    const text = execFileSync(screen, ['inspect', file], { encoding: 'utf8' });
    const groups = await duckRowGroups(file);
    if (summary.row_group_rows.join() !== groups.join()) problems.push(`row groups ${summary.row_group_rows} != DuckDB ${groups}`);
    await checkCounts(file, summary, problems);
    pairs = await checkChunkMetadata(file, text, problems);
  } catch (e) {
    problems.push(`failed: ${e.stderr ?? e.message}`);
  }
  const name = path.basename(file);
  if (problems.length) {
    failed++;
    process.stdout.write(`FAIL ${name}\n  ${problems.join('\n  ')}\n`);
  } else {
    passed++;
    process.stdout.write(`ok   ${name} (counts, min/max, ${pairs} chunk metadata pairs as DuckDB reads them)\n`);
  }
}
finish(passed, failed);
