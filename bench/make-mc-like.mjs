#!/usr/bin/env node
// Usage: node bench/make-mc-like.mjs OUT.parquet N [ROW_GROUP_ROWS] [narrow]
// Writes the synthetic "MC-like" dataset of the benchmarks with DuckDB: id BIGINT
// (0..N-1), VDV (log-normal, median ~2.2), EA_CG_z (~normal, mean 720, sd 280) and
// 216 uniform [0,1) columns Gamma_i_j_k (i,j,k in 1..6): 219 columns, zstd, row
// groups of 122880 rows. Values are deterministic (DuckDB's hash of the row id), so
// a given N always gives the same data. Same recipe as the project's parquet-oracle
// make-mc-like tool; uses the interop tests' pinned DuckDB (tests/interop).
// `narrow` keeps only id, VDV, EA_CG_z and Gamma_5_1_5 (the line benchmark's columns,
// with the same values as in the full file), for datasets of tens of millions of rows.
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../tests/interop/package.json'));
const { DuckDBInstance } = await import(pathToFileURL(require.resolve('@duckdb/node-api')).href);

const [out, nText, rgText, shape] = process.argv.slice(2);
if (!out || !/^\d+$/.test(nText ?? '')) {
  process.stderr.write('usage: node make-mc-like.mjs OUT.parquet N [ROW_GROUP_ROWS]\n');
  process.exit(2);
}
const n = Number(nText);
const rg = rgText && rgText !== '-' ? Number(rgText) : 122880;
// 53 random bits from hash(id * 1024 + stream), as a uniform double in [0, 1).
const U = (s) => `((hash(i * 1024 + ${s}) >> 11)::DOUBLE / 9007199254740992.0)`;
// Irwin-Hall sum of four uniforms, rescaled to unit variance.
const Z = (s) => `((${U(s)} + ${U(s + 1)} + ${U(s + 2)} + ${U(s + 3)} - 2.0) * 1.7320508075688772)`;
const cols = ['i::BIGINT AS id', `exp(0.8 + 0.5 * ${Z(1)}) AS VDV`, `720.0 + 280.0 * ${Z(5)} AS EA_CG_z`];
let k = 0;
for (let a = 1; a <= 6; a++) {
  for (let b = 1; b <= 6; b++) {
    for (let c = 1; c <= 6; c++) {
      const s = 100 + k++;
      if (shape !== 'narrow' || (a === 5 && b === 1 && c === 5)) cols.push(`${U(s)} AS Gamma_${a}_${b}_${c}`);
    }
  }
}
const instance = await DuckDBInstance.create(':memory:');
const conn = await instance.connect();
const t0 = process.hrtime.bigint();
await conn.run(`COPY (SELECT ${cols.join(', ')} FROM range(${n}) t(i)) TO '${out.replace(/'/g, "''")}' (FORMAT parquet, COMPRESSION zstd, ROW_GROUP_SIZE ${rg})`);
const ms = Number(process.hrtime.bigint() - t0) / 1e6;
process.stdout.write(JSON.stringify({ file: out, rows: n, columns: cols.length, write_ms: Math.round(ms) }) + '\n');
