#!/usr/bin/env node
// Usage: node check-converted.mjs SCREEN OUTDIR FIXTURE.parquet...
// Runs `SCREEN convert FIXTURE OUT --compression C` for each codec and checks with
// DuckDB that OUT holds what FIXTURE holds: the same schema (names, physical types,
// repetition, converted and logical types), the same row groups (but those of no
// rows, which our writer does not write), and every value
// equal in order — which implies the same summary, codecs and encodings aside.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { duckRowGroups, duckRows, duckSchema, finish, sameJs, show } from './lib.mjs';

const [screen, outdir, ...fixtures] = process.argv.slice(2);
if (!screen || !outdir || fixtures.length === 0) {
  process.stderr.write('usage: node check-converted.mjs SCREEN OUTDIR FIXTURE.parquet...\n');
  process.exit(2);
}
fs.mkdirSync(outdir, { recursive: true });
let passed = 0, failed = 0;
for (const fixture of fixtures) {
  const original = { schema: await duckSchema(fixture), groups: await duckRowGroups(fixture), data: await duckRows(fixture) };
  for (const codec of ['zstd', 'snappy', 'none']) {
    const out = path.join(outdir, `${path.basename(fixture, '.parquet')}.${codec}.parquet`);
    const problems = [];
    try {
      execFileSync(screen, ['convert', fixture, out, '--compression', codec], { stdio: ['ignore', 'ignore', 'pipe'] });
    } catch (e) {
      problems.push(`screen convert failed: ${e.stderr}`);
    }
    if (!problems.length) {
      const schema = await duckSchema(out);
      if (JSON.stringify(schema) !== JSON.stringify(original.schema)) problems.push(`schema differs:\n    ${JSON.stringify(schema)}\n    ${JSON.stringify(original.schema)}`);
      // Row groups of no rows are not written (docs/parquet.md); the others are kept.
      const groups = await duckRowGroups(out);
      const kept = original.groups.filter((n) => n > 0);
      if (groups.join() !== kept.join()) problems.push(`row groups ${groups} != ${kept}`);
      const data = await duckRows(out);
      if (data.rows.length !== original.data.rows.length) problems.push(`${data.rows.length} rows != ${original.data.rows.length}`);
      let bad = 0;
      for (let r = 0; r < Math.min(data.rows.length, original.data.rows.length) && bad < 5; r++) {
        for (let k = 0; k < original.data.columns.length; k++) {
          if (!sameJs(data.rows[r][k], original.data.rows[r][k]) && bad++ < 5) {
            problems.push(`row ${r} ${original.data.columns[k]}: ${show(data.rows[r][k])} != ${show(original.data.rows[r][k])}`);
          }
        }
      }
    }
    const name = `${path.basename(fixture)} -> ${codec}`;
    if (problems.length) {
      failed++;
      process.stdout.write(`FAIL ${name}\n  ${problems.join('\n  ')}\n`);
    } else {
      passed++;
      process.stdout.write(`ok   ${name} (${original.data.rows.length} rows, DuckDB reads the same)\n`);
    }
  }
}
finish(passed, failed);
