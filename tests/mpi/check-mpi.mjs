#!/usr/bin/env node
// Usage: node check-mpi.mjs SCREEN MPIRUN OUTDIR REPO_ROOT CASE
// `screen` under `mpirun --oversubscribe -n P` against the same command in one process.
// Cases:
//   generate-P  the parts of `mpirun -n P screen generate -o DIR/` are, read by DuckDB
//               in the manifest's order, row for row and value for value the file one
//               process writes; the manifest lists each part's rows, size and CRC-32
//               (node's zlib.crc32), and the summary is printed once
//   parts       `screen generate --parts 3` (no mpirun): the same
//   screen-P    `screen RULES DIR --json`, `compare`, `tune` under mpirun -n P print the
//               JSON one process prints for the one-file dataset; tune with each goal
//               (a count, --match-*, --min-rpi), a --range, a scanned second param, and
//               a param that is no additive offset (bisection, grid scan)
//   fail-rank   a rank whose part cannot be written (a directory in its place) and a
//               dataset directory that cannot be created: non-zero exit, the error
//               printed once, no manifest
//   fail-part   a screen and a tune of a dataset whose part 1 is corrupt: exit 2, the
//               error once
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { duckQuery, finish, sameJs, show } from '../interop/lib.mjs';

const [screen, mpirun, outdir, root, which] = process.argv.slice(2);
if (!which) {
  process.stderr.write('usage: node check-mpi.mjs SCREEN MPIRUN OUTDIR REPO_ROOT CASE\n');
  process.exit(2);
}
// OMPI_MCA_mtl: without the Omni-Path/OFI transports this machine lacks, whose start-up
// costs each mpirun about 0.3 s (docs/scaling.md).
const env = { OMPI_MCA_mtl: '^psm,psm2,ofi', ...process.env, OMPI_ALLOW_RUN_AS_ROOT: '1', OMPI_ALLOW_RUN_AS_ROOT_CONFIRM: '1', OMPI_MCA_rmaps_base_oversubscribe: '1' };
const work = path.join(outdir, which);
fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
const nominal = path.join(root, 'datasets/nominal.toml');
const genArgs = ['generate', nominal, '-n', '2400', '--seed', '5', '--row-group-size', '400', '-q'];
const run = (ranks, args, extraEnv = {}) => {
  const cmd = ranks ? mpirun : screen;
  const all = ranks ? ['--oversubscribe', '-n', String(ranks), screen, ...args] : args;
  return spawnSync(cmd, all, { env: { ...env, ...extraEnv }, encoding: 'utf8', maxBuffer: 1 << 26 });
};
const lit = (s) => `'${String(s).replace(/'/g, "''")}'`;
const problems = [];
let passed = 0, failed = 0;
const check = (name) => {
  if (problems.length) {
    failed++;
    process.stdout.write(`FAIL ${name}\n  ${problems.slice(0, 12).join('\n  ')}\n`);
  } else {
    passed++;
    process.stdout.write(`ok   ${name}\n`);
  }
  problems.length = 0;
};

const oneFile = () => {
  const one = path.join(work, 'one.parquet');
  execFileSync(screen, [...genArgs, '-o', one], { stdio: ['ignore', 'ignore', 'inherit'] });
  return one;
};

async function checkParts(dir, one, parts) {
  const manifest = JSON.parse(fs.readFileSync(path.join(dir, 'manifest.json'), 'utf8'));
  if (manifest.parts.length !== parts) problems.push(`${manifest.parts.length} parts, expected ${parts}`);
  let at = 0;
  for (const p of manifest.parts) {
    const bytes = fs.readFileSync(path.join(dir, p.file));
    if (p.rows[0] !== at) problems.push(`${p.file} begins at ${p.rows[0]}, expected ${at}`);
    at = p.rows[1];
    if (p.bytes !== bytes.length) problems.push(`${p.file}: manifest says ${p.bytes} bytes, file has ${bytes.length}`);
    const crc = zlib.crc32(bytes).toString(16).padStart(8, '0');
    if (p.crc32 !== crc) problems.push(`${p.file}: manifest CRC-32 ${p.crc32}, file ${crc}`);
  }
  if (at !== 2400 || manifest.provenance.seed !== '5' || manifest.provenance.n !== '2400') problems.push('manifest rows or provenance');
  const files = manifest.parts.map((p) => lit(path.join(dir, p.file))).join(', ');
  const a = await duckQuery(`SELECT * FROM read_parquet([${files}])`);
  const b = await duckQuery(`SELECT * FROM read_parquet(${lit(one)})`);
  if (a.length !== b.length) problems.push(`${a.length} rows in the parts, ${b.length} in the file`);
  let bad = 0;
  b.forEach((row, r) => {
    for (const [k, v] of Object.entries(row)) {
      if (!sameJs(a[r]?.[k], v) && bad++ < 8) problems.push(`row ${r} ${k}: parts ${show(a[r]?.[k])}, file ${show(v)}`);
    }
  });
}

if (which.startsWith('generate-') || which === 'parts') {
  const ranks = which === 'parts' ? 0 : Number(which.slice('generate-'.length));
  const one = oneFile();
  const dir = path.join(work, 'parts');
  const r = run(ranks, [...genArgs.filter((a) => a !== '-q'), '-o', dir, ...(ranks ? [] : ['--parts', '3'])]);
  if (r.status !== 0) problems.push(`exit ${r.status}: ${r.stderr}`);
  const wrote = (r.stdout.match(/^wrote /gm) ?? []).length;
  if (wrote !== 1) problems.push(`the summary printed ${wrote} times:\n${r.stdout}`);
  if (r.status === 0) await checkParts(dir, one, ranks || 3);
  check(`${which}: the parts' union equals the one-process file`);
} else if (which.startsWith('screen-')) {
  const ranks = Number(which.slice('screen-'.length));
  const one = oneFile();
  const dir = path.join(work, 'parts');
  const g = run(ranks, [...genArgs, '-o', dir]);
  if (g.status !== 0) problems.push(`generate: exit ${g.status}: ${g.stderr}`);
  const bench = path.join(root, 'rules/benchmark.req'), fresh = path.join(root, 'rules/new.req');
  const commands = [
    ['screen', [bench, '@DATA', '--format', 'json']],
    ['screen --limit', [bench, '@DATA', '--format', 'json', '--limit', '0.5']],
    ['compare', ['compare', bench, fresh, '@DATA', '--format', 'json', '--limit-from', bench]],
    ['tune', ['tune', fresh, '@DATA', '--format', 'json', '--param', 'q', '--match-switchover', bench]],
    ['tune --min-rpi', ['tune', fresh, '@DATA', '--format', 'json', '--param', 'q', '--min-rpi', '--limit-from', bench]],
    ['tune --min-rpi --range', ['tune', fresh, '@DATA', '--format', 'json', '--param', 'q', '--min-rpi', '--range', '-5:10']],
    ['tune --included --range', ['tune', fresh, '@DATA', '--format', 'json', '--param', 'q', '--included', '700', '--range', '0:20']],
    ['tune scan', ['tune', fresh, '@DATA', '--format', 'json', '--param', 'm=-1400:-600:3', '--param', 'q', '--match-included', bench, '--limit-from', bench]],
    ['tune scan --min-rpi', ['tune', fresh, '@DATA', '--format', 'json', '--param', 'm=-1400:-600:3', '--param', 'q', '--min-rpi', '--limit', '0.5']],
    ['tune bisection', ['tune', fresh, '@DATA', '--format', 'json', '--param', 'm', '--included', '900']],
    ['tune grid', ['tune', fresh, '@DATA', '--format', 'json', '--param', 'm', '--min-rpi', '--range', '-1400:-600']],
  ];
  for (const [name, args] of commands) {
    const alone = run(0, args.map((a) => (a === '@DATA' ? one : a)));
    // The collectives' traffic line (main.cpp) is printed only by a command that ran
    // across the ranks, not on rank 0 alone.
    const ranked = run(ranks, args.map((a) => (a === '@DATA' ? dir : a)), { MOUNTSCREEN_MPI_TRAFFIC: '1' });
    if (ranked.status === 0 && !ranked.stderr.includes(`{"ranks": ${ranks},`)) {
      problems.push(`${name} on ${ranks} ranks did not run across them: no traffic line in\n${ranked.stderr}`);
    }
    if (alone.status !== 0) problems.push(`${name} alone: exit ${alone.status}: ${alone.stderr}`);
    if (ranked.status !== 0) problems.push(`${name} on ${ranks} ranks: exit ${ranked.status}: ${ranked.stderr}`);
    if (alone.status !== 0 || ranked.status !== 0) continue;
    // The dataset's name is the only difference the two runs may have.
    const a = JSON.parse(alone.stdout.replaceAll(JSON.stringify(one).slice(1, -1), '@DATA'));
    const b = JSON.parse(ranked.stdout.replaceAll(JSON.stringify(dir).slice(1, -1), '@DATA'));
    if (JSON.stringify(a) !== JSON.stringify(b)) {
      problems.push(`${name}: the JSON differs\n    alone: ${JSON.stringify(a).slice(0, 600)}\n    ranks: ${JSON.stringify(b).slice(0, 600)}`);
    }
  }
  // Goals that cannot be met: the same exit code (1: the nearest count, 2: bad input),
  // the same output, and the error once.
  for (const args of [
    ['tune', fresh, '@DATA', '--format', 'json', '--param', 'q', '--included', '100', '--range', '3:3'],
    ['tune', fresh, '@DATA', '--format', 'json', '--param', 'q', '--included', '99999'],
  ]) {
    const alone = run(0, args.map((a) => (a === '@DATA' ? one : a)));
    const ranked = run(ranks, args.map((a) => (a === '@DATA' ? dir : a)));
    const errors = (r) => (r.stderr.match(/error\[/g) ?? []).length;
    const same = alone.stdout.replaceAll(one, '@DATA') === ranked.stdout.replaceAll(dir, '@DATA');
    if (alone.status === 0 || ranked.status !== alone.status || !same || errors(ranked) !== errors(alone)) {
      problems.push(`${args.slice(5).join(' ')}: alone exit ${alone.status} with ${errors(alone)} errors, on ${ranks} ranks exit ${ranked.status} with ${errors(ranked)}${same ? '' : ', another output'}:\n${ranked.stderr}`);
    }
  }
  check(`${which}: screen, compare and tune on ${ranks} ranks print the one-process JSON`);
} else if (which === 'fail-rank') {
  const dir = path.join(work, 'parts');
  // An earlier complete dataset in the directory: its manifest must go.
  const g = run(3, [...genArgs, '-o', dir]);
  if (g.status !== 0) problems.push(`generate: exit ${g.status}: ${g.stderr}`);
  fs.rmSync(path.join(dir, 'part-00001.parquet'));
  fs.mkdirSync(path.join(dir, 'part-00001.parquet'));
  const r = run(3, [...genArgs, '-o', dir]);
  const errors = (r.stderr.match(/error\[/g) ?? []).length;
  if (r.status === 0) problems.push('exit 0 with an unwritable part');
  if (errors !== 1 || !r.stderr.includes('error[write-failed]') || !r.stderr.includes('part-00001.parquet')) {
    problems.push(`expected one write-failed error naming part-00001.parquet, got:\n${r.stderr}`);
  }
  if (fs.existsSync(path.join(dir, 'manifest.json'))) problems.push('a manifest was written');
  // Rank 1 fails at the end of its first part: rank 0, with parts 0, 2, 4, stops at its
  // next chunk instead of writing its last part. The parts are large (8,000 rows, about
  // 0.2 s each) so that rank 0's two further parts outlast the failure's announcement
  // even when the machine is busy and the ranks oversubscribed.
  const early = path.join(work, 'early');
  fs.mkdirSync(path.join(early, 'part-00001.parquet'), { recursive: true });
  const bigArgs = genArgs.map((a) => (a === '2400' ? '48000' : a));
  const r3 = run(2, [...bigArgs, '--parts', '6', '-o', early]);
  if (r3.status === 0 || (r3.stderr.match(/error\[/g) ?? []).length !== 1) {
    problems.push(`a rank failing early: exit ${r3.status}, expected one error:\n${r3.stderr}`);
  }
  if (fs.existsSync(path.join(early, 'part-00004.parquet'))) problems.push('rank 0 went on to its last part after rank 1 failed');
  if (fs.existsSync(path.join(early, 'manifest.json'))) problems.push('a manifest was written (early failure)');
  const blocker = path.join(work, 'a-file');
  fs.writeFileSync(blocker, 'x');
  const r2 = run(2, [...genArgs, '-o', path.join(blocker, 'parts')]);
  if (r2.status === 0 || (r2.stderr.match(/error\[/g) ?? []).length !== 1) {
    problems.push(`an uncreatable directory: exit ${r2.status}, expected one error:\n${r2.stderr}`);
  }
  check('fail-rank: a failing rank stops every rank, the error printed once, no manifest');
} else if (which === 'fail-part') {
  const dir = path.join(work, 'parts');
  const g = run(2, [...genArgs, '--compression', 'none', '-o', dir]);
  if (g.status !== 0) problems.push(`generate: exit ${g.status}: ${g.stderr}`);
  // Every page of part 1 overwritten, its footer kept and its size the same: opening
  // (and the manifest's check) succeeds, the decoder meets the damage on rank 1 only.
  const part = path.join(dir, 'part-00001.parquet');
  const bytes = fs.readFileSync(part);
  const footer = bytes.readUInt32LE(bytes.length - 8);
  bytes.fill(0xff, 4, bytes.length - 8 - footer);
  fs.writeFileSync(part, bytes);
  const bench = path.join(root, 'rules/benchmark.req');
  for (const args of [
    [bench, dir, '--format', 'json'],
    ['tune', path.join(root, 'rules/new.req'), dir, '--param', 'q', '--match-switchover', bench],
  ]) {
    const r = run(2, args);
    const errors = (r.stderr.match(/error\[/g) ?? []).length;
    if (r.status !== 2 || errors !== 1 || !r.stderr.includes('part-00001.parquet')) {
      problems.push(`${args[0]}: exit ${r.status}, expected 2 with one error naming part-00001.parquet:\n${r.stderr}`);
    }
  }
  check('fail-part: a corrupt part on one rank stops every rank (screen, tune), the error printed once');
} else {
  process.stderr.write(`unknown case ${which}\n`);
  process.exit(2);
}
finish(passed, failed);
