#!/usr/bin/env node
// Build step (engine/report/CMakeLists.txt): copies the JavaScript libraries the report
// inlines with every non-ASCII character written as a \uXXXX escape. A handful of such
// characters ("…", "−", "≥" in vega's formatters) put Chromium on its slower path for
// text beyond Latin-1 (the page decoded and the script parsed as two-byte text); as
// ASCII, the first chart is drawn about 0.1 s sooner (docs/benchmarks.md, report
// section). In these bundles they all sit in string and template literals, where the
// escape is the same character; a character anywhere else (an identifier, a regular
// expression) stops the build rather than change what the code means, and the copy
// is checked to still parse.
// usage: node ascii_scripts.mjs OUT_DIR IN.js...
import fs from 'node:fs';
import path from 'node:path';
import vm from 'node:vm';

const [outDir, ...inputs] = process.argv.slice(2);
if (!outDir || !inputs.length) {
  console.error('usage: node ascii_scripts.mjs OUT_DIR IN.js...');
  process.exit(2);
}
const escape = (ch) => '\\u' + ch.charCodeAt(0).toString(16).padStart(4, '0');

// The offsets of the characters inside string literals and untagged template
// literals, from a small lexer of (minified) JavaScript: strings, templates with their
// ${...} nesting, regular expressions (told from a division by the token before, the
// usual rule), comments. A lexer that lost its way would put an offset elsewhere and
// stop the build; it cannot silently change the code.
function literalOffsets(text) {
  const inLiteral = new Set();
  const braces = [];  // per open '{' or '${': whether it closes a template substitution
  let prev = '';      // the last significant token's last character, or a keyword
  let i = 0, inClass = false;
  const word = /[A-Za-z0-9_$]/;
  const regexAfter = (p) => p === '' || /[(,=:[!&|?{};+\-*%<>~^]/.test(p) ||
    ['return', 'typeof', 'case', 'do', 'else', 'in', 'of', 'new', 'delete', 'void', 'throw', 'instanceof', 'yield', 'await'].includes(p);
  const template = (tagged) => {  // at the character after a backtick or a closing '}' of ${
    for (; i < text.length; i++) {
      const c = text[i];
      if (c === '\\') { i++; continue; }
      if (c === '`') { i++; return; }
      if (c === '$' && text[i + 1] === '{') { braces.push(tagged ? 'tagged' : 'template'); i += 2; return; }
      if (!tagged && text.charCodeAt(i) > 127) inLiteral.add(i);
    }
  };
  while (i < text.length) {
    const c = text[i];
    if (c === '"' || c === "'") {
      for (i++; i < text.length && text[i] !== c; i++) {
        if (text[i] === '\\') i++;
        else if (text.charCodeAt(i) > 127) inLiteral.add(i);
      }
      i++, prev = 'x';
    } else if (c === '`') {
      const tagged = word.test(prev.slice(-1)) && !regexAfter(prev) || prev === ')' || prev === ']';
      i++, template(tagged), prev = 'x';
    } else if (c === '/' && text[i + 1] === '/') {
      while (i < text.length && text[i] !== '\n') i++;
    } else if (c === '/' && text[i + 1] === '*') {
      i = text.indexOf('*/', i + 2) + 2;
    } else if (c === '/' && regexAfter(prev)) {
      for (i++, inClass = false; i < text.length && (text[i] !== '/' || inClass); i++) {
        if (text[i] === '\\') i++;
        else if (text[i] === '[') inClass = true;
        else if (text[i] === ']') inClass = false;
      }
      for (i++; word.test(text[i] ?? ''); i++);  // flags
      prev = 'x';
    } else if (c === '{') {
      braces.push('block'), prev = c, i++;
    } else if (c === '}') {
      const b = braces.pop();
      i++;
      if (b === 'template' || b === 'tagged') template(b === 'tagged'), prev = 'x';
      else prev = c;
    } else if (word.test(c)) {
      const start = i;
      while (i < text.length && word.test(text[i])) i++;
      prev = text.slice(start, i);
    } else {
      if (!/\s/.test(c)) prev = c;
      i++;
    }
  }
  if (braces.length) throw new Error('the lexer lost its way (unbalanced braces at the end)');
  return inLiteral;
}
fs.mkdirSync(outDir, {recursive: true});
for (const input of inputs) {
  const text = fs.readFileSync(input, 'utf8');
  const literal = literalOffsets(text);
  let out = '';
  for (let i = 0; i < text.length; i++) {
    if (text.charCodeAt(i) <= 127) { out += text[i]; continue; }
    if (!literal.has(i)) {
      console.error(`${input}: non-ASCII character outside a string literal at offset ${i}: ${text.slice(i - 40, i + 10)}`);
      process.exit(1);
    }
    out += escape(text[i]);  // UTF-16 units: an astral character becomes its surrogate pair
  }
  new vm.Script(out, {filename: path.basename(input)});  // throws if the escaping broke it
  const file = path.join(outDir, path.basename(input));
  fs.writeFileSync(file + '.tmp', out);
  fs.renameSync(file + '.tmp', file);
}
