// Builds the page of `lrp edit` into the Python package (src/lrp/ui/static/) or --outdir DIR.
// Deterministic: same lockfile + same sources -> same bytes (no timestamps, no hashes of paths).
import { buildParserFile } from "@lezer/generator";
import * as esbuild from "esbuild";
import { mkdirSync, readFileSync, writeFileSync, copyFileSync, rmSync, readdirSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const at = args.indexOf("--outdir");
const outdir = resolve(at >= 0 ? args[at + 1] : join(here, "..", "src", "lrp", "ui", "static"));

// 1. The LRP grammar -> a Lezer parser module (generated into src/, not committed).
const gen = join(here, "src");
mkdirSync(gen, { recursive: true });
const grammar = readFileSync(join(here, "src", "lrp.grammar"), "utf8");
const { parser, terms } = buildParserFile(grammar, { fileName: "lrp.grammar", moduleStyle: "es" });
writeFileSync(join(gen, "lrp-parser.js"), parser);
writeFileSync(join(gen, "lrp-parser.terms.js"), terms);

// 2. Bundle: the app (JS + CSS) and the layout worker. Everything local, no CDN.
mkdirSync(outdir, { recursive: true });
for (const name of readdirSync(outdir)) rmSync(join(outdir, name), { recursive: true });
await esbuild.build({
  entryPoints: { app: join(here, "src", "main.ts") },
  bundle: true,
  minify: !process.env.LRP_NO_MINIFY, // LRP_NO_MINIFY=1: readable names in a profile (never committed)
  format: "iife",
  target: "es2020",
  outdir,
  legalComments: "eof",
  charset: "utf8",
  logLevel: "warning",
});
copyFileSync(join(here, "node_modules", "elkjs", "lib", "elk-worker.min.js"), join(outdir, "elk-worker.js"));
copyFileSync(join(here, "src", "index.html"), join(outdir, "index.html"));
console.log(`built the page into ${outdir}`);
