// The TextMate grammar, tokenized by VS Code's own engine (vscode-textmate + oniguruma), with
// the Python grammar VS Code uses embedded between [ and ].
"use strict";

const test = require("node:test");
const assert = require("node:assert/strict");
const fs = require("node:fs");
const path = require("node:path");
const textmate = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const ROOT = path.resolve(__dirname, "..");
const GRAMMARS = {
  "source.lrp": path.join(ROOT, "syntaxes", "lrp.tmLanguage.json"),
  "source.python": require.resolve("tm-grammars/grammars/python.json"),
};

async function loadGrammar() {
  const wasm = fs.readFileSync(require.resolve("vscode-oniguruma/release/onig.wasm"));
  await oniguruma.loadWASM(wasm.buffer.slice(wasm.byteOffset, wasm.byteOffset + wasm.byteLength));
  const registry = new textmate.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
      createOnigString: (text) => new oniguruma.OnigString(text),
    }),
    loadGrammar: async (scopeName) => {
      const file = GRAMMARS[scopeName];
      if (!file) return null;
      return textmate.parseRawGrammar(fs.readFileSync(file, "utf8"), file);
    },
  });
  return registry.loadGrammar("source.lrp");
}

// Every token of `text` as {text, scopes}, line by line, carrying the rule stack over.
function tokenize(grammar, text) {
  const found = [];
  let stack = textmate.INITIAL;
  for (const line of text.split("\n")) {
    const result = grammar.tokenizeLine(line, stack);
    for (const token of result.tokens) {
      found.push({ text: line.slice(token.startIndex, token.endIndex), scopes: token.scopes });
    }
    stack = result.ruleStack;
  }
  return found;
}

function scopesOf(tokens, text) {
  const token = tokens.find((t) => t.text === text);
  assert.ok(token, `no token '${text}' in ${JSON.stringify(tokens.map((t) => t.text))}`);
  return token.scopes;
}

let grammar;
test.before(async () => {
  grammar = await loadGrammar();
});

test("declarations name machines, states, events and variables", () => {
  const tokens = tokenize(grammar, "(machine follower (state moving) (event go [True]) (var n := [1]))");
  assert.ok(scopesOf(tokens, "machine").includes("storage.type.machine.lrp"));
  assert.ok(scopesOf(tokens, "follower").includes("entity.name.type.machine.lrp"));
  assert.ok(scopesOf(tokens, "moving").includes("entity.name.function.state.lrp"));
  assert.ok(scopesOf(tokens, "go").includes("entity.name.event.lrp"));
  assert.ok(scopesOf(tokens, "n").includes("variable.other.definition.lrp"));
  assert.ok(scopesOf(tokens, ":=").includes("keyword.operator.assignment.lrp"));
});

test("transitions: keywords, arrows, numbers and names with hyphens", () => {
  const tokens = tokenize(grammar, "(ontime 500 look-left -> t-back t-x) (on bump *-> end)");
  assert.ok(scopesOf(tokens, "ontime").includes("keyword.control.ontime.lrp"));
  assert.ok(scopesOf(tokens, "500").includes("constant.numeric.lrp"));
  assert.ok(scopesOf(tokens, "look-left").includes("variable.other.name.lrp"));
  assert.ok(scopesOf(tokens, "->").includes("keyword.operator.arrow.lrp"));
  assert.ok(scopesOf(tokens, "*->").includes("keyword.operator.arrow.lrp"));
});

test("comments run to the end of the line, but not inside blocks", () => {
  const tokens = tokenize(grammar, "; a comment (state x)\n(var s := [';'])");
  assert.deepEqual(scopesOf(tokens, "; a comment (state x)"), ["source.lrp", "comment.line.semicolon.lrp"]);
  assert.ok(!tokens.some((t) => t.text.includes(";") && t.scopes.includes("comment.line.semicolon.lrp") && t.text !== "; a comment (state x)"));
});

test("blocks are Python: builtins, strings holding ] and nested brackets stay inside", () => {
  const tokens = tokenize(grammar, "(running [print(']'); xs = [1, [2]]; y = 3] (state after))");
  const inBlock = (t) => t.scopes.includes("meta.embedded.block.python");
  assert.ok(scopesOf(tokens, "print").some((s) => s.endsWith(".python")));
  assert.ok(inBlock(tokens.find((t) => t.text === "print")));
  const y = tokens.find((t) => t.text.trim() === "y");
  assert.ok(y && inBlock(y), "the text after a string holding ']' and a nested list is still Python");
  assert.ok(scopesOf(tokens, "after").includes("entity.name.function.state.lrp"));
  assert.ok(!inBlock(tokens.find((t) => t.text === "after")));
});

test("multi-line blocks carry the Python scope across lines", () => {
  const tokens = tokenize(grammar, "(onentry [\n  if done:\n      motors.stop()\n  ])\n(state z)");
  assert.ok(scopesOf(tokens, "if").includes("meta.embedded.block.python"));
  assert.ok(scopesOf(tokens, "if").some((s) => s.startsWith("keyword.control") && s.endsWith(".python")));
  assert.ok(scopesOf(tokens, "z").includes("entity.name.function.state.lrp"));
});

test("every example program tokenizes with its blocks closed at the end", () => {
  const examples = path.resolve(ROOT, "..", "..", "examples");
  const files = fs.readdirSync(examples, { recursive: true }).filter((f) => f.endsWith(".lrp"));
  assert.ok(files.length >= 6);
  for (const file of files) {
    const text = fs.readFileSync(path.join(examples, file), "utf8");
    const tokens = tokenize(grammar, text + "\n(state probe)");
    const probe = tokens.find((t) => t.text === "probe");
    assert.ok(probe && !probe.scopes.includes("meta.embedded.block.python"), file);
  }
});
