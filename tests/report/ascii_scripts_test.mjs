// engine/report/ascii_scripts.mjs on small scripts: the non-ASCII characters of string
// and untagged template literals become \u escapes and the script means the same (run
// before and after), and a non-ASCII character in a regular expression, a tagged
// template, an identifier or a comment stops it, since an escape there could change
// the meaning (or the lexer could not tell).
// usage: node ascii_scripts_test.mjs
import {spawnSync} from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import vm from 'node:vm';
import {fileURLToPath} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const tool = path.join(here, '../../engine/report/ascii_scripts.mjs');
const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ascii-scripts-'));
let failures = 0;
const fail = (m) => { failures++; console.error('FAIL: ' + m); };
const run = (name, text) => {
  const input = path.join(dir, name);
  fs.writeFileSync(input, text);
  const out = path.join(dir, 'out');
  const r = spawnSync(process.execPath, [tool, out, input], {encoding: 'utf8'});
  return {status: r.status, stderr: r.stderr, text: r.status === 0 ? fs.readFileSync(path.join(out, name), 'utf8') : null};
};
const result = (text) => vm.runInNewContext(text + '\n;result', {});

// Kept: the characters in strings, templates (with substitutions and nested braces),
// beside regular expressions and divisions that contain quotes.
const good = [
  'var a = "caf\u00e9 \u2026", b = \'\u2212\' + 1, re = /["\'`]/g, d = 6 / 2 / 3;',
  'var t = `\u2265 ${ {k: "\u2013"}.k } ${a.length > 2 ? `\u2026${1}` : ""}`;',
  'function f(x) { return x ? "\u00b5" : /[/"]+/.test(x); }',
  'var result = [a, b, re.source, d, t, f(0), f(""), "\ud83d\ude00"];',
].join('\n');
const g = run('good.js', good);
if (g.status !== 0) fail(`good.js rejected: ${g.stderr}`);
else {
  if (/[^\x00-\x7f]/.test(g.text)) fail('good.js: non-ASCII left in the output');
  if (JSON.stringify(result(g.text)) !== JSON.stringify(result(good))) {
    fail(`good.js means something else: ${JSON.stringify(result(g.text))} vs ${JSON.stringify(result(good))}`);
  }
}
// Refused: places where an escape is not the same character, or not a literal at all.
for (const [name, text] of [
  ['regex.js', 'var result = /\u2026+/.test("x");'],
  ['tagged.js', 'var result = String.raw`\u2026`;'],
  ['identifier.js', 'var caf\u00e9 = 1, result = caf\u00e9;'],
  ['comment.js', '// \u2026\nvar result = 1;'],
]) {
  const r = run(name, text);
  if (r.status === 0) fail(`${name}: accepted, should stop (${JSON.stringify(r.text)})`);
}
fs.rmSync(dir, {recursive: true, force: true});
if (failures) process.exit(1);
console.log('ascii_scripts: all cases as expected');
