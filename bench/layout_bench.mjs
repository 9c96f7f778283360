// Time of the page's first layout of a machine (frontend/src/layout.ts: LayoutStore.layout,
// elkjs, then the wrapping of a long row into rows) in Node, for a ring of N states and an
// isolated one (the machine of bench/page_bench.py), in the page's default pane (462 x 395).
// Run from the repository: node bench/layout_bench.mjs [--states 300] [--runs 7]
//   [--against OTHER_CHECKOUT]   (another checkout's layout.ts, runs alternating with this one's)
// Figures: the process's CPU ms (user + system: elkjs runs in this thread; a loaded machine
// inflates it far less than wall time) and wall ms per layout, medians over the runs after a
// warm-up run of each. Both are bundled with this checkout's esbuild; elkjs's Web Worker is
// replaced by its bundled copy (the same algorithm, in this thread), label widths by the
// page's fallback (7.5 px a character) as Node has no canvas.
import { mkdtempSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";
import { createRequire } from "node:module";

const root = resolve(dirname(fileURLToPath(import.meta.url)), "..");
const require = createRequire(join(root, "frontend", "package.json"));
const esbuild = require("esbuild");
const bundled = require.resolve("elkjs/lib/elk.bundled.js");

const args = process.argv.slice(2);
const option = (name, fallback) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
const states = Number(option("--states", "300"));
const runs = Number(option("--runs", "7"));
const against = option("--against", null);
const PANE = { w: 462, h: 395 };

globalThis.document = { createElement: () => ({ getContext: () => null }) };

async function load(checkout, folder, label) {
  const out = join(folder, `${label}.mjs`);
  await esbuild.build({
    entryPoints: [join(checkout, "frontend", "src", "layout.ts")],
    bundle: true, format: "esm", platform: "node", outfile: out, logLevel: "warning",
    plugins: [{
      name: "elk-in-this-thread",
      setup(build) {
        build.onResolve({ filter: /elk-api(\.js)?$/ }, () => ({ path: "elk-shim", namespace: "shim" }));
        build.onLoad({ filter: /.*/, namespace: "shim" }, () => ({
          contents: `import ELK from ${JSON.stringify(bundled)}; export default class { constructor() { return new ELK(); } }`,
          resolveDir: root,
        }));
      },
    }],
  });
  return import(pathToFileURL(out).href);
}

function machine(n) {
  const names = Array.from({ length: n }, (_, i) => `s${i}`);
  names.splice(1, 0, "k0");
  return {
    path: "big",
    states: names.map((name, line) => ({ name, line: line + 2, machines: [], spawns: [] })),
    transitions: Array.from({ length: n }, (_, i) => ({
      id: i, kind: "ontime", label: `t${i}`, name: null, source: `s${i}`, target: `s${(i + 1) % n}`,
      trigger: 50, ontime: 50, line: n + 2 + i,
    })),
  };
}

async function once(mod) {
  const store = new mod.LayoutStore();
  const c0 = process.cpuUsage(), t0 = performance.now();
  const boxes = await store.layout(machine(states), PANE);
  const wall = performance.now() - t0, c = process.cpuUsage(c0);
  const ys = new Set([...boxes.values()].map((b) => Math.round(b.y)));
  return { cpu: (c.user + c.system) / 1000, wall, rows: ys.size };
}

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const folder = mkdtempSync(join(tmpdir(), "lrp-layout-bench-"));
try {
  const who = [["this", await load(root, folder, "this")]];
  if (against) who.unshift(["against", await load(resolve(against), folder, "against")]);
  const got = new Map(who.map(([label]) => [label, []]));
  for (const [, mod] of who) await once(mod); // warm-up: the JIT, elkjs's set-up
  for (let r = 0; r < runs; r++) {
    for (const [label, mod] of who) got.get(label).push(await once(mod));
  }
  console.log(`first layout of a ${states}-state ring (+1 isolated state), pane ${PANE.w}x${PANE.h}, ${runs} runs each, alternating`);
  console.log(`${"checkout".padEnd(10)}${"cpu ms".padStart(10)}${"wall ms".padStart(10)}${"distinct y".padStart(12)}`);
  for (const [label, list] of got) {
    console.log(`${label.padEnd(10)}${median(list.map((x) => x.cpu)).toFixed(0).padStart(10)}`
      + `${median(list.map((x) => x.wall)).toFixed(0).padStart(10)}${String(list[0].rows).padStart(12)}`);
  }
} finally {
  rmSync(folder, { recursive: true, force: true });
}
