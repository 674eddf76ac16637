#!/usr/bin/env node
// Usage: node check-csv.mjs SCREEN OUTDIR FIXTURE.parquet...
// Runs `SCREEN convert FIXTURE OUT.csv` and checks with DuckDB's read_csv that OUT
// holds every value of FIXTURE: read with the fixture's column types (every column of a
// type CSV carries as text: booleans, integers, FLOAT, DOUBLE, VARCHAR; fixtures with
// others are skipped by name), values compared exactly (NaN = NaN, -0 != +0, NULL
// apart from the empty string "", which DuckDB reads as NULL unless
// allow_quoted_nulls = false). mc_like_small is also read with DuckDB's own type
// detection, as a spreadsheet or pandas.read_csv would: every number must come back
// the same.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { duckQuery, duckRows, duck, finish, sameJs, show } from './lib.mjs';

const [screen, outdir, ...fixtures] = process.argv.slice(2);
if (!screen || !outdir || fixtures.length === 0) {
  process.stderr.write('usage: node check-csv.mjs SCREEN OUTDIR FIXTURE.parquet...\n');
  process.exit(2);
}
fs.mkdirSync(outdir, { recursive: true });
const lit = (s) => `'${String(s).replace(/'/g, "''")}'`;
const textTypes = new Set(['BOOLEAN', 'TINYINT', 'SMALLINT', 'INTEGER', 'BIGINT', 'UTINYINT', 'USMALLINT', 'UINTEGER', 'UBIGINT', 'FLOAT', 'DOUBLE', 'VARCHAR']);

async function csvRows(file, types) {
  const columns = types ? `, columns = {${types.map((t) => `${lit(t.name)}: ${lit(t.type)}`).join(', ')}}` : '';
  const r = await (await duck()).runAndReadAll(`SELECT * FROM read_csv(${lit(file)}, header = true, delim = ',', quote = '"', escape = '"', allow_quoted_nulls = false${columns})`);
  return { columns: r.columnNames(), rows: r.getRowsJS() };
}

function compare(got, want, problems, numeric = false) {
  if (JSON.stringify(got.columns) !== JSON.stringify(want.columns)) problems.push(`columns ${got.columns} != ${want.columns}`);
  if (got.rows.length !== want.rows.length) problems.push(`${got.rows.length} rows != ${want.rows.length}`);
  let bad = 0;
  for (let r = 0; r < Math.min(got.rows.length, want.rows.length) && bad < 5; r++) {
    for (let k = 0; k < want.columns.length; k++) {
      const a = got.rows[r][k], b = want.rows[r][k];
      const same = numeric && a !== null && b !== null ? Object.is(Number(a), Number(b)) || (Number.isNaN(Number(a)) && Number.isNaN(Number(b))) : sameJs(a, b);
      if (!same && bad++ < 5) problems.push(`row ${r} ${want.columns[k]}: ${show(a)} != ${show(b)}`);
    }
  }
}

let passed = 0, failed = 0;
for (const fixture of fixtures) {
  const name = path.basename(fixture, '.parquet');
  const types = (await duckQuery(`DESCRIBE SELECT * FROM read_parquet(${lit(fixture)})`)).map((r) => ({ name: r.column_name, type: r.column_type }));
  const other = types.filter((t) => !textTypes.has(t.type));
  if (other.length || types.length === 0) {
    process.stdout.write(`skip ${name}: ${other.map((t) => t.type).join(', ') || 'no columns'} (not a plain CSV type)\n`);
    continue;
  }
  const out = path.join(outdir, `${name}.csv`);
  const problems = [];
  try {
    execFileSync(screen, ['convert', fixture, out], { stdio: ['ignore', 'ignore', 'pipe'] });
  } catch (e) {
    problems.push(`screen convert failed: ${e.stderr}`);
  }
  if (!problems.length) {
    const want = await duckRows(fixture);
    if (want.rows.length > 0) compare(await csvRows(out, types), want, problems);
    if (name === 'mc_like_small') compare(await csvRows(out, null), want, problems, true);
  }
  if (problems.length) {
    failed++;
    process.stdout.write(`FAIL ${name}.csv\n  ${problems.join('\n  ')}\n`);
  } else {
    passed++;
    process.stdout.write(`ok   ${name}.csv (DuckDB's read_csv reads what the Parquet file holds)\n`);
  }
}
finish(passed, failed);
