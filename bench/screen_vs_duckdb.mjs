#!/usr/bin/env node
// Usage: node bench/screen_vs_duckdb.mjs SCREEN RULES.req FILE.parquet THREADS REPEAT [SERVER]
// The two sides of screen_vs_duckdb.sh, alternating in one run on the same file:
//  ours  : `SCREEN RULES FILE --format json` (the full report: counts, per-requirement
//          fails, limit and switch-over thresholds with BT/AT-I/BT-E/RPI), wall clock
//          of the whole process from spawn to exit, started by bench/launcher.py (a
//          small process: a fork of this one, DuckDB loaded, would cost more than
//          screen's own start; /bin/true is timed the same way, as the floor), best of
//          REPEAT
//  ours, in process: with SERVER (bench/screen_server.cpp), the same screen as a call in
//          a process started once before timing, the way DuckDB's side is timed: the
//          footer is read, the rules bound, the data scanned and the report rendered
//          on every call; process start and exit are what it leaves out
//  DuckDB: SELECT count(*) FILTER (WHERE EA_CG_z <= 1250*Gamma_5_1_5 + 95.7) FROM
//          read_parquet(FILE) with THREADS threads, best of REPEAT (instance created
//          once, before timing); for scale, the same count also summing VDV (the three
//          columns screen decodes) and the count with quantile_cont(VDV, 0.95) of the
//          included rows (screen's limit threshold, which must agree)
// Also the CPU time (user + sys) of each: the child's rusage for screen,
// process.cpuUsage() around the query for DuckDB (its threads run in this process).
// Prints one JSON object; fails when the included counts differ.
import { spawn } from 'node:child_process';
import readline from 'node:readline';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../tests/interop/package.json'));
const { DuckDBInstance } = await import(pathToFileURL(require.resolve('@duckdb/node-api')).href);

const [screen, rules, file, threads = '2', repeatText = '5', serverPath] = process.argv.slice(2);
const repeat = Number(repeatText);
const lit = (s) => `'${s.replace(/'/g, "''")}'`;
const instance = await DuckDBInstance.create(':memory:', { threads });
const conn = await instance.connect();
const rows = Number((await conn.runAndReadAll(`SELECT num_rows FROM parquet_file_metadata(${lit(file)})`)).getRowObjectsJS()[0].num_rows);
const columns = Number((await conn.runAndReadAll(`SELECT count(*) AS n FROM parquet_schema(${lit(file)}) WHERE num_children IS NULL`)).getRowObjectsJS()[0].n);
const cond = 'EA_CG_z <= 1250*Gamma_5_1_5 + 95.7';
const sql = `SELECT count(*) FILTER (WHERE ${cond}) AS n FROM read_parquet(${lit(file)})`;
// Two more DuckDB queries, for scale only (the target is the bare count above): the
// count while also reading the metric column (the three columns screen must decode),
// and the count with the limit threshold (quantile_cont of the included VDVs: the
// first number of screen's report beyond the counts).
const sqlThree = `SELECT count(*) FILTER (WHERE ${cond}) AS n, sum(VDV) AS s FROM read_parquet(${lit(file)})`;
const sqlLimit = `SELECT count(*) FILTER (WHERE inc) AS n, quantile_cont(VDV, 0.95) FILTER (WHERE inc) AS q95
  FROM (SELECT VDV, ${cond} AS inc FROM read_parquet(${lit(file)}))`;
const ms = (t0) => Number(process.hrtime.bigint() - t0) / 1e6;
const ours = [], duck = [], oursCpu = [], duckCpu = [], duckThree = [], duckLimit = [];
const inproc = [], inprocCpu = [];
let q95 = null;
let report = null, count = null;
const launcher = spawn('/usr/bin/python3', [path.join(here, 'launcher.py')], { stdio: ['pipe', 'pipe', 'inherit'] });
const replies = readline.createInterface({ input: launcher.stdout })[Symbol.asyncIterator]();
const launch = async (argv) => {
  launcher.stdin.write(JSON.stringify(argv) + '\n');
  const r = JSON.parse((await replies.next()).value);
  if (r.code !== 0) throw new Error(`${argv.join(' ')} exited with ${r.code}`);
  return r;
};
// The in-process side: one line per run, one JSON line back (bench/screen_server.cpp).
let server = null, serverReplies = null;
if (serverPath) {
  server = spawn(serverPath, [rules, file], { stdio: ['pipe', 'pipe', 'inherit'] });
  serverReplies = readline.createInterface({ input: server.stdout })[Symbol.asyncIterator]();
}
const callServer = async () => {
  server.stdin.write('run\n');
  const next = await serverReplies.next();
  if (next.done) throw new Error(`${serverPath} ended early`);
  return JSON.parse(next.value);
};
if (server) await callServer();  // its pool threads started, outside the timing
let serverReport = null;
const spawnMs = [];
for (let i = 0; i < repeat; i++) spawnMs.push((await launch(['/bin/true'])).wall_ms);
// Each timed item starts from an idle machine: without the pause, the process started
// right after a query shared the cores with DuckDB's threads winding down (and node's
// garbage collector), which doubled a third of our runs.
const settle = () => new Promise((done) => setTimeout(done, 30));
for (let i = 0; i < repeat; i++) {
  await settle();
  const r = await launch([screen, rules, file, '--format', 'json']);
  report = JSON.parse(r.stdout);
  ours.push(r.wall_ms);
  oursCpu.push(r.cpu_ms);
  if (server) {
    await settle();
    const s = await callServer();
    serverReport = s.report;
    inproc.push(s.wall_ms);
    inprocCpu.push(s.cpu_ms);
  }
  await settle();
  const c0 = process.cpuUsage();
  const t0 = process.hrtime.bigint();
  count = Number((await conn.runAndReadAll(sql)).getRowObjectsJS()[0].n);
  duck.push(ms(t0));
  const c1 = process.cpuUsage(c0);
  duckCpu.push((c1.user + c1.system) / 1000);
  await settle();
  const t1 = process.hrtime.bigint();
  await conn.runAndReadAll(sqlThree);
  duckThree.push(ms(t1));
  await settle();
  const t2 = process.hrtime.bigint();
  q95 = Number((await conn.runAndReadAll(sqlLimit)).getRowObjectsJS()[0].q95);
  duckLimit.push(ms(t2));
}
launcher.stdin.end();
if (server) server.stdin.end();
if (serverReport && JSON.stringify(serverReport) !== JSON.stringify(report)) {
  process.stderr.write('MISMATCH: the in-process report differs from the CLI\'s\n');
  process.exit(1);
}
if (report.n_included !== count || Math.abs(q95 - report.limit.value) > 1e-12 * Math.abs(q95)) {
  process.stderr.write(`limit: screen ${report.limit.value}, DuckDB quantile_cont ${q95}\n`);
  process.stderr.write(`MISMATCH: screen includes ${report.n_included}, DuckDB counts ${count}\n`);
  process.exit(1);
}
process.stdout.write(JSON.stringify({ rows, columns, threads: Number(threads), loadavg: os.loadavg(), spawn_true_ms: spawnMs, ours_ms: ours, duck_ms: duck, ours_cpu_ms: oursCpu, duck_cpu_ms: duckCpu,
  duck_three_ms: duckThree, duck_limit_ms: duckLimit, inproc_ms: inproc, inproc_cpu_ms: inprocCpu,
  n_included: count, limit: report.limit.value, switch_over: report.switch_over.value }) + '\n');
