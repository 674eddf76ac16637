#!/usr/bin/env node
// Usage: node check-cpuset.mjs SCREEN LAUNCHER OUTDIR REPO_ROOT CASE
// The threads of `screen generate` keep to the CPU set the process is given, and the
// executor sizes itself to it: observed from outside, in /proc, while the command runs.
// Every process of the run (found by a marker variable in its environment) is sampled
// every 50 ms: each thread's Cpus_allowed_list, the CPUs it was seen on (stat field 39)
// and its CPU time. A thread "computes" when its CPU time reaches a quarter of the
// process's busiest thread's (Open MPI's own threads stay near zero).
// Cases:
//   bind-to-core  `mpirun --bind-to core -n 2` (LAUNCHER is mpirun): the two ranks have
//                 disjoint CPU sets, every thread of a rank keeps to its rank's set, and
//                 a rank computes on as many threads as its set has CPUs; against
//                 `--bind-to none`, where each rank computes on every CPU of the machine
//   taskset       `taskset -c C screen` (one process), C the first and the last CPU:
//                 one thread, on C; against the same command alone, which computes on
//                 every CPU it may use
//   cgroup-quota  `screen` started in a new cgroup (v1 `cpu` or v2) with a quota of one
//                 CPU: one thread; skipped without root or a writable cgroup hierarchy
//   srun          `srun --mpi=pmix --cpu-bind=cores -n 2` (LAUNCHER is srun, with a
//                 running Slurm): as bind-to-core (scripts/check-srun.sh)
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const [screen, launcher, outdir, root, which] = process.argv.slice(2);
if (!which) {
  process.stderr.write('usage: node check-cpuset.mjs SCREEN LAUNCHER OUTDIR REPO_ROOT CASE\n');
  process.exit(2);
}
const work = path.join(outdir, `cpuset-${which}`);
fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
const nominal = path.join(root, 'datasets/nominal.toml');
// About 1 s of one core per process (generate makes about 40,000 setups/s per core).
const generate = (n, out) => ['generate', nominal, '-n', String(n), '-o', path.join(work, out), '-q'];
const marker = 'MOUNTSCREEN_CHECK_CPUSET';

// Each case is one check: what it found wrong, printed with the runner's closing line.
const problems = [];
const verdict = (name) => {
  const ok = problems.length === 0;
  process.stdout.write(ok ? `ok   ${name}\n` : `FAIL ${name}\n  ${problems.slice(0, 12).join('\n  ')}\n`);
  process.stdout.write(`${ok ? 1 : 0} passed, ${ok ? 0 : 1} failed\n`);
  process.exitCode = ok ? 0 : 1;
};

// "0-2,5" -> [0, 1, 2, 5]
const cpuList = (text) => text.trim().split(',').filter(Boolean).flatMap((r) => {
  const [a, b] = r.split('-').map(Number);
  return Array.from({ length: (b ?? a) - a + 1 }, (_, i) => a + i);
});
const field = (status, name) => status.match(new RegExp(`^${name}:\\s*(.*)$`, 'm'))?.[1] ?? '';
const read = (file) => { try { return fs.readFileSync(file, 'utf8'); } catch { return null; } };
const mine = (() => {
  const s = read('/proc/self/status');
  return cpuList(field(s, 'Cpus_allowed_list'));
})();

// The processes whose environment carries `token`, each as
// {rank, cpus, threads: Map(tid -> {cpus, seen: Set, jiffies})}, kept from the last
// sample in which each could be read.
function sample(token, into) {
  for (const pid of fs.readdirSync('/proc').filter((d) => /^\d+$/.test(d))) {
    const env = read(`/proc/${pid}/environ`);
    if (!env || !env.split('\0').includes(`${marker}=${token}`)) continue;
    const comm = (read(`/proc/${pid}/comm`) ?? '').trim();
    if (!comm.startsWith('screen')) continue;  // the launcher's own processes, a shell
    const status = read(`/proc/${pid}/status`);
    if (!status) continue;
    const vars = Object.fromEntries(env.split('\0').map((kv) => [kv.slice(0, kv.indexOf('=')), kv.slice(kv.indexOf('=') + 1)]));
    const p = into.get(pid) ?? { rank: vars.OMPI_COMM_WORLD_RANK ?? vars.PMIX_RANK ?? vars.SLURM_PROCID ?? '0', threads: new Map() };
    p.cpus = cpuList(field(status, 'Cpus_allowed_list'));
    let tids = [];
    try { tids = fs.readdirSync(`/proc/${pid}/task`); } catch { continue; }
    for (const tid of tids) {
      const ts = read(`/proc/${pid}/task/${tid}/status`), st = read(`/proc/${pid}/task/${tid}/stat`);
      if (!ts || !st) continue;
      const f = st.slice(st.lastIndexOf(')') + 2).split(' ');  // f[0] is stat field 3
      const t = p.threads.get(tid) ?? { seen: new Set() };
      t.cpus = cpuList(field(ts, 'Cpus_allowed_list'));
      t.seen.add(Number(f[39 - 3]));
      t.jiffies = Number(f[14 - 3]) + Number(f[15 - 3]);
      p.threads.set(tid, t);
    }
    into.set(pid, p);
  }
}

// Runs `cmd args` with the marker in its environment, sampling until it exits.
function watch(cmd, args, extraEnv = {}) {
  const token = `${process.pid}-${Math.random().toString(36).slice(2)}`;
  // Open MPI's MTLs for Omni-Path and OFI fabrics load libpsm, libpsm2 and libfabric
  // in MPI_Init, whose constructors move the calling thread to CPU 0 and back (about
  // 0.2 s, before screen has started any thread; docs/scaling.md): not what is checked
  // here, and no fabric of theirs is on this machine.
  const env = { OMPI_MCA_mtl: '^psm,psm2,ofi', ...process.env, ...extraEnv, [marker]: token, OMPI_ALLOW_RUN_AS_ROOT: '1', OMPI_ALLOW_RUN_AS_ROOT_CONFIRM: '1' };
  return new Promise((resolve) => {
    const child = spawn(cmd, args, { env, stdio: ['ignore', 'pipe', 'pipe'] });
    let stderr = '';
    child.stdout.on('data', () => {});
    child.stderr.on('data', (d) => { stderr += d; });
    const procs = new Map();
    const timer = setInterval(() => sample(token, procs), 50);
    child.on('close', (status) => {
      clearInterval(timer);
      if (status !== 0) problems.push(`${cmd} ${args.join(' ')}: exit ${status}: ${stderr}`);
      const list = [...procs.values()].sort((a, b) => Number(a.rank) - Number(b.rank));
      for (const p of list) {
        const most = Math.max(...[...p.threads.values()].map((t) => t.jiffies));
        p.computing = [...p.threads.values()].filter((t) => t.jiffies >= Math.max(3, most / 4)).length;
      }
      resolve(list);
    });
  });
}

const show = (p) => `rank ${p.rank}: CPUs ${p.cpus.join(',')}, ${p.threads.size} threads, ${p.computing} computing`;

// Every thread of p may run only on p's CPUs and was seen only there.
function keepsToItsSet(p) {
  for (const [tid, t] of p.threads) {
    if (t.cpus.some((c) => !p.cpus.includes(c))) problems.push(`rank ${p.rank}, thread ${tid}: allowed CPUs ${t.cpus.join(',')} outside the rank's ${p.cpus.join(',')}`);
    if ([...t.seen].some((c) => !p.cpus.includes(c))) problems.push(`rank ${p.rank}, thread ${tid}: ran on CPU ${[...t.seen].join(',')}, outside ${p.cpus.join(',')}`);
  }
}

async function ranksKeepApart(cmd, bound, unbound) {
  if (mine.length < 2) {
    process.stdout.write(`SKIP: ${which} needs 2 CPUs, this process may use ${mine.length}\n`);
    return;
  }
  const ranks = await watch(cmd, [...bound, screen, ...generate(80000, 'bound/')]);
  if (ranks.length !== 2) problems.push(`observed ${ranks.length} ranks, expected 2`);
  for (const p of ranks) {
    keepsToItsSet(p);
    if (p.cpus.length < 1 || p.cpus.length >= mine.length) problems.push(`${show(p)}: not bound to a part of the machine's ${mine.join(',')}`);
    if (p.computing !== p.cpus.length) problems.push(`${show(p)}: expected ${p.cpus.length} computing`);
  }
  if (ranks.length === 2 && ranks[0].cpus.some((c) => ranks[1].cpus.includes(c))) problems.push(`the ranks share CPUs: ${show(ranks[0])}; ${show(ranks[1])}`);
  // Unbound, the same observation sees each rank compute on every CPU: the count above
  // is the executor's sizing, not a limit of what /proc shows.
  const free = await watch(cmd, [...unbound, screen, ...generate(80000, 'free/')]);
  if (free.length !== 2) problems.push(`unbound: observed ${free.length} ranks, expected 2`);
  for (const p of free) {
    if (p.cpus.length !== mine.length || p.computing !== mine.length) problems.push(`unbound ${show(p)}: expected CPUs ${mine.join(',')} and ${mine.length} computing`);
  }
  process.stdout.write(`  bound:   ${ranks.map(show).join('; ')}\n  unbound: ${free.map(show).join('; ')}\n`);
  verdict(`${which}: each rank's threads keep to its own CPUs, as many computing as it has`);
}

// Alone in a process restricted to one CPU (argv prefix, or a cgroup entered by `enter`).
async function oneCpu(label, prefix) {
  const [p] = await watch(prefix[0], [...prefix.slice(1), ...generate(40000, 'one.parquet')]);
  if (!p) problems.push('the process was not observed');
  else {
    keepsToItsSet(p);
    if (p.threads.size !== 1 || p.computing !== 1) problems.push(`${show(p)}: expected one thread`);
    process.stdout.write(`  ${label}: ${show(p)}\n`);
  }
}

async function alone() {
  const [p] = await watch(screen, generate(40000, 'all.parquet'));
  if (p && p.computing !== mine.length) problems.push(`alone: ${show(p)}: expected ${mine.length} computing`);
  if (p) process.stdout.write(`  alone: ${show(p)}\n`);
}

// A new cgroup below this process's own with a quota of one CPU: [directory, how to
// set the quota], or null where none can be made.
function quotaGroup() {
  const groups = (read('/proc/self/cgroup') ?? '').split('\n').map((l) => l.split(':'));
  const v1 = groups.find((g) => g.length >= 3 && g[1].split(',').includes('cpu'));
  const v2 = groups.find((g) => g.length >= 3 && g[0] === '0' && g[1] === '');
  const name = `check-cpuset-${process.pid}`;
  const tryMake = (base, quota) => {
    try {
      fs.mkdirSync(path.join(base, name));
    } catch { return null; }
    const dir = path.join(base, name);
    try {
      quota(dir);
      return dir;
    } catch {
      fs.rmdirSync(dir);
      return null;
    }
  };
  for (const mount of ['/sys/fs/cgroup/cpu', '/sys/fs/cgroup/cpu,cpuacct']) {
    if (!v1 || !fs.existsSync(path.join(mount, 'cpu.cfs_quota_us'))) continue;
    const dir = tryMake(path.join(mount, v1.slice(2).join(':')), (d) => {
      const period = Number(fs.readFileSync(path.join(d, 'cpu.cfs_period_us'), 'utf8'));
      fs.writeFileSync(path.join(d, 'cpu.cfs_quota_us'), String(period));
    });
    if (dir) return dir;
  }
  if (v2 && fs.existsSync('/sys/fs/cgroup/cgroup.controllers')) {
    const base = path.join('/sys/fs/cgroup', v2.slice(2).join(':'));
    const dir = tryMake(base, (d) => fs.writeFileSync(path.join(d, 'cpu.max'), '100000 100000'));
    if (dir) return dir;
  }
  return null;
}

if (which === 'bind-to-core') {
  await ranksKeepApart(launcher, ['--bind-to', 'core', '-n', '2'], ['--bind-to', 'none', '-n', '2']);
} else if (which === 'srun') {
  await ranksKeepApart(launcher, ['--mpi=pmix', '--cpu-bind=cores', '-n', '2'], ['--mpi=pmix', '--cpu-bind=none', '-n', '2']);
} else if (which === 'taskset') {
  if (mine.length < 2) process.stdout.write(`SKIP: taskset needs 2 CPUs, this process may use ${mine.length}\n`);
  else {
    for (const c of [mine[0], mine.at(-1)]) await oneCpu(`taskset -c ${c}`, ['taskset', '-c', String(c), screen]);
    await alone();
    verdict('taskset: a process given one CPU computes on one thread, on that CPU');
  }
} else if (which === 'cgroup-quota') {
  const dir = os.userInfo().uid === 0 && mine.length >= 2 ? quotaGroup() : null;
  if (!dir) process.stdout.write('SKIP: cgroup-quota needs root, 2 CPUs and a cgroup (v1 cpu, or v2) where a group can be made\n');
  else {
    try {
      await oneCpu(`cgroup ${dir}, quota 1 CPU`, ['sh', '-c', `echo $$ > ${dir}/cgroup.procs && exec "$0" "$@"`, screen]);
    } finally {
      fs.rmdirSync(dir);
    }
    verdict('cgroup-quota: a process in a cgroup with a quota of one CPU computes on one thread');
  }
} else {
  process.stderr.write(`unknown case ${which}\n`);
  process.exit(2);
}
