// The TextMate grammar (syntaxes/frb.tmLanguage.json) on every shipped seed: every keyword,
// number, string, comment and name gets a scope of its kind. The tokens are found by a lexer
// of this file's own, after grammar/friq.pest, and each is checked against the scopes
// vscode-textmate gives the characters it covers.
//
// Run: node --test editors/vscode/test/ with vscode-textmate and vscode-oniguruma where node
// finds them (CI: `npm ci` of this folder's package.json into target/grammar-test, then
// NODE_PATH=target/grammar-test/node_modules).
"use strict";

const assert = require("node:assert");
const fs = require("node:fs");
const path = require("node:path");
const test = require("node:test");

const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const root = path.join(__dirname, "..", "..", "..");
const grammarPath = path.join(__dirname, "..", "syntaxes", "frb.tmLanguage.json");

// The grammar's keywords; `q` is one only in `(q = ...)`.
const KEYWORDS = new Set(
  ("rulebase description environment process in gymnasium settings state action label unit " +
    "universe points step scaling terms resolution start term triangle trapezoid phrase " +
    "quality typical if then and is any").split(" ")
);

/** Scope families: a token of each kind must carry a scope starting with one of them. */
const FAMILIES = {
  comment: ["comment"],
  string: ["string"],
  number: ["constant.numeric"],
  keyword: ["keyword", "storage", "constant.language"],
  name: ["entity.name", "variable", "constant.other"],
};

/** The lexemes of a text: `{kind, start, end, text}` with offsets into the text. */
function lex(text) {
  const tokens = [];
  const word = /[A-Za-z0-9_-]/;
  let i = 0;
  while (i < text.length) {
    const c = text[i];
    const start = i;
    if (/\s/.test(c)) {
      i++;
      continue;
    }
    let kind;
    if (c === "#") {
      while (i < text.length && text[i] !== "\n") i++;
      kind = "comment";
    } else if (c === '"') {
      i++;
      while (i < text.length && text[i] !== '"') i += text[i] === "\\" ? 2 : 1;
      i++;
      kind = "string";
    } else if (/[0-9.+-]/.test(c) || /^(inf|nan)/i.test(text.slice(i, i + 3))) {
      const m = /^[+-]?(?:infinity|inf|nan|(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)/i.exec(text.slice(i));
      const before = i > 0 ? text[i - 1] : " ";
      if (m && m[0].length > 0 && !word.test(text[i + m[0].length] || " ") && !word.test(before)) {
        i += m[0].length;
        kind = "number";
      }
    }
    if (!kind && /[A-Za-z_]/.test(c)) {
      while (i < text.length && word.test(text[i])) i++;
      const w = text.slice(start, i);
      const q = w === "q" && /\(\s*$/.test(text.slice(0, start)) && /^\s*=/.test(text.slice(i));
      kind = KEYWORDS.has(w) || q ? "keyword" : "name";
    }
    if (!kind) {
      i++;
      continue; // punctuation and operators: not checked
    }
    tokens.push({ kind, start, end: i, text: text.slice(start, i) });
  }
  return tokens;
}

async function loadGrammar() {
  const wasm = fs.readFileSync(require.resolve("vscode-oniguruma/release/onig.wasm")).buffer;
  const onigLib = oniguruma.loadWASM(wasm).then(() => ({
    createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
    createOnigString: (s) => new oniguruma.OnigString(s),
  }));
  const registry = new vsctm.Registry({
    onigLib,
    loadGrammar: async (scope) =>
      scope === "source.frb"
        ? vsctm.parseRawGrammar(fs.readFileSync(grammarPath, "utf8"), grammarPath)
        : null,
  });
  return registry.loadGrammar("source.frb");
}

/** The scopes of every character of a text, from vscode-textmate, line by line. */
function scopesOf(grammar, text) {
  const scopes = new Array(text.length).fill(null);
  let stack = vsctm.INITIAL;
  let offset = 0;
  for (const line of text.split("\n")) {
    const result = grammar.tokenizeLine(line, stack);
    for (const t of result.tokens) {
      for (let k = t.startIndex; k < Math.min(t.endIndex, line.length); k++) scopes[offset + k] = t.scopes;
    }
    stack = result.ruleStack;
    offset += line.length + 1;
  }
  return scopes;
}

function seeds() {
  const dir = path.join(root, "rulebases");
  return fs.readdirSync(dir).filter((f) => f.endsWith(".frb")).sort().map((f) => path.join(dir, f));
}

test("the lexer of this test finds each kind of token", () => {
  const kinds = lex('if x is "a b" then go (q = -1.5e3) # c').map((t) => `${t.kind}:${t.text}`);
  assert.deepStrictEqual(kinds, [
    "keyword:if", "name:x", "keyword:is", 'string:"a b"', "keyword:then", "name:go",
    "keyword:q", "number:-1.5e3", "comment:# c",
  ]);
});

test("every keyword, number, string, comment and name of every shipped seed gets its scope", async () => {
  const grammar = await loadGrammar();
  const files = seeds();
  assert.ok(files.length >= 3, "the shipped seeds are found");
  const counts = {};
  for (const file of files) {
    const text = fs.readFileSync(file, "utf8");
    const scopes = scopesOf(grammar, text);
    for (const token of lex(text)) {
      counts[token.kind] = (counts[token.kind] || 0) + 1;
      for (let k = token.start; k < token.end; k++) {
        if (text[k] === "\n") continue;
        const got = scopes[k] || [];
        const ok = got.some((s) => FAMILIES[token.kind].some((f) => s.startsWith(f)));
        const line = text.slice(0, k).split("\n").length;
        assert.ok(
          ok,
          `${path.basename(file)}:${line}: ${token.kind} \`${token.text}\` has the scopes ${got.join(" ")}`
        );
      }
    }
  }
  for (const kind of Object.keys(FAMILIES)) assert.ok(counts[kind] > 0, `the seeds hold a ${kind}`);
});
