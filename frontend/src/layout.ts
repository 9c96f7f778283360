/** Node positions for machine diagrams: elkjs (in its Web Worker) lays a machine out the first
 * time; afterwards known nodes keep their positions and new ones are placed next to a
 * neighbour in free space, so an edit never moves what was there. A machine whose layout
 * is one long row (a chain of a few hundred states) is laid out again wrapped into rows. */
import ELK, { type ElkNode } from "elkjs/lib/elk-api.js";
import type { MachineDef } from "./protocol";

export interface Box { x: number; y: number; w: number; h: number }

/** The diagram pane's size (px). */
export interface Pane { w: number; h: number }

/** The margins (px) the fitted view leaves around the drawing, left and right / top and bottom. */
const FIT_MARGIN_X = 30;
const FIT_MARGIN_Y = 40;
/** The fitted view never zooms in further than this. */
export const FIT_MAX = 1.4;

/** The view that shows every box in the pane, centred: `k` the zoom, (x, y) the translation. */
export function fitView(boxes: Iterable<Box>, pane: Pane): { k: number; x: number; y: number } | null {
  const e = extent(boxes);
  if (!e) return null;
  const x0 = e[0] - FIT_MARGIN_X, y0 = e[1] - FIT_MARGIN_Y, x1 = e[2] + FIT_MARGIN_X, y1 = e[3] + FIT_MARGIN_Y;
  const k = Math.min(FIT_MAX, pane.w / (x1 - x0), pane.h / (y1 - y0));
  return { k, x: (pane.w - (x1 - x0) * k) / 2 - x0 * k, y: (pane.h - (y1 - y0) * k) / 2 - y0 * k };
}

/** A layout fitted at a zoom below this is "long" when it is also far wider than the pane
 * (WRAP_ASPECT): its names would be under 5 px high. The line follower's machines fit at
 * 0.63-0.68 in the page's default pane (462 x 395 px) and stay as they are; a chain of
 * 8 states in that pane (1,400 px wide) fits at 0.32 and is wrapped. */
export const WRAP_BELOW = 0.4;
/** ... and far wider means: its width / height (with the fit's margins) over this many
 * times the pane's. */
export const WRAP_ASPECT = 2;

/** Left, top, right and bottom of the smallest rectangle holding all of `boxes`. */
export type Extent = [number, number, number, number];

export function extent(boxes: Iterable<Box>): Extent | null {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const b of boxes) {
    x0 = Math.min(x0, b.x); y0 = Math.min(y0, b.y);
    x1 = Math.max(x1, b.x + b.w); y1 = Math.max(y1, b.y + b.h);
  }
  return x0 === Infinity ? null : [x0, y0, x1, y1];
}

/** Would a drawing of extent `e`, fitted in `pane`, be a long row that wrapping shows larger? */
function longExtent([x0, y0, x1, y1]: Extent, pane: Pane): boolean {
  if (pane.w <= 0 || pane.h <= 0) return false;
  const w = x1 - x0 + 2 * FIT_MARGIN_X, h = y1 - y0 + 2 * FIT_MARGIN_Y;
  const k = Math.min(FIT_MAX, pane.w / w, pane.h / h);
  return k < WRAP_BELOW && w / h > WRAP_ASPECT * (pane.w / pane.h);
}

/** Would the layout of `boxes`, fitted in `pane`, be a long row that wrapping shows larger? */
export function tooLong(boxes: Iterable<Box>, pane: Pane): boolean {
  const e = extent(boxes);
  return e !== null && longExtent(e, pane);
}

/** The pseudo-node that wildcard transitions (`*->`) start from. */
export const WILDCARD = "*";

const NODE_H = 34;
const GAP = 40;

const elk = new ELK({ workerUrl: "/static/elk-worker.js" });

let measureCtx: CanvasRenderingContext2D | null = null;
export function textWidth(text: string, font = "13px sans-serif"): number {
  if (!measureCtx) measureCtx = document.createElement("canvas").getContext("2d");
  if (!measureCtx) return text.length * 7.5;
  measureCtx.font = font;
  return measureCtx.measureText(text).width;
}

/** Label widths by state name: a machine is laid out again after every edit, and measuring
 * 300 labels each time costs more than the rest of the layout. */
const labelWidths = new Map<string, number>();

export function nodeSize(name: string, spawns: boolean): { w: number; h: number } {
  if (name === WILDCARD) return { w: 30, h: 30 };
  let width = labelWidths.get(name);
  if (width === undefined) {
    width = Math.ceil(textWidth(name, "600 13px sans-serif"));
    if (labelWidths.size > 10_000) labelWidths.clear();
    labelWidths.set(name, width);
  }
  return { w: Math.max(70, width + (spawns ? 44 : 28)), h: NODE_H };
}

/** Node names of a machine's diagram: its states, and `*` when it has wildcards. */
export function diagramNodes(def: MachineDef): string[] {
  const names = def.states.map((s) => s.name);
  if (def.transitions.some((t) => t.kind === "wildcard")) names.push(WILDCARD);
  return names;
}

function overlaps(a: Box, b: Box, margin: number): boolean {
  return a.x < b.x + b.w + margin && b.x < a.x + a.w + margin && a.y < b.y + b.h + margin && b.y < a.y + a.h + margin;
}

/** Layouts per machine path, kept for the whole page life (across edits and reconnects). */
export class LayoutStore {
  private positions = new Map<string, Map<string, Box>>();
  private running = new Map<string, Promise<Map<string, Box>>>();

  known(path: string): Map<string, Box> | undefined {
    return this.positions.get(path);
  }

  /** Positions for every node of `def`. Synchronous when only a few nodes are new. `pane`:
   * the size of the pane it is shown in, for a machine laid out anew (a long one is
   * wrapped into rows of about the pane's aspect); the positions of a machine laid out
   * before never change with it. */
  layout(def: MachineDef, pane?: Pane): Map<string, Box> | Promise<Map<string, Box>> {
    const nodes = diagramNodes(def);
    const spawning = new Set(def.states.filter((s) => s.machines.length || (s.spawns ?? []).length).map((s) => s.name));
    const old = this.positions.get(def.path);
    const keep = old ? nodes.filter((n) => old.has(n)) : [];
    if (!old || keep.length === 0) {
      const busy = this.running.get(def.path);
      if (busy) return busy.then(() => this.layout(def, pane));
      const p = this.elkLayout(def, nodes, spawning, pane).then((boxes) => {
        this.positions.set(def.path, boxes);
        this.running.delete(def.path);
        return boxes;
      });
      this.running.set(def.path, p);
      return p;
    }
    const boxes = new Map<string, Box>();
    for (const n of keep) {
      const b = old.get(n)!;
      const size = nodeSize(n, spawning.has(n));
      // a renamed label may change the width; the position (top left) stays. The same box
      // object when nothing changed: the diagram keeps what was drawn from it at a glance.
      boxes.set(n, b.w === size.w && b.h === size.h ? b : { x: b.x, y: b.y, w: size.w, h: size.h });
    }
    for (const n of nodes) {
      if (!boxes.has(n)) boxes.set(n, this.place(def, n, boxes, spawning.has(n), pane));
    }
    // forgotten nodes stay remembered: undoing a deletion brings a state back where it was
    const merged = new Map(old);
    for (const [n, b] of boxes) merged.set(n, b);
    this.positions.set(def.path, merged);
    return boxes;
  }

  /** A free spot for a new node: right of (then below) a connected known node, else right of
   * everything. Never overlaps a placed node. A spot that would make the drawing a long row
   * in `pane` (`tooLong`) by widening it is not taken: the node starts a row below
   * everything instead, at the left, so a machine typed one state after the other wraps as
   * ELK's wrapped layouts do. */
  private place(def: MachineDef, name: string, placed: Map<string, Box>, spawns: boolean, pane?: Pane): Box {
    const size = nodeSize(name, spawns);
    const neighbours: Box[] = [];
    for (const t of def.transitions) {
      const source = t.kind === "wildcard" ? WILDCARD : t.source;
      if (t.target === name && source && placed.has(source)) neighbours.push(placed.get(source)!);
      if (source === name && placed.has(t.target)) neighbours.push(placed.get(t.target)!);
    }
    const all = [...placed.values()];
    const free = (b: Box) => !all.some((o) => overlaps(b, o, 16));
    const e = extent(all);
    // widens the drawing into a long row?
    const lengthens = (c: Box) => !!pane && !!e && c.x + c.w > e[2]
      && longExtent([e[0], Math.min(e[1], c.y), c.x + c.w, Math.max(e[3], c.y + c.h)], pane);
    const candidates: Box[] = [];
    const rightOf = new Set<Box>(); // the spots just right of a neighbour
    for (const n of neighbours) {
      for (let k = 0; k < 12; k++) {
        const right = { x: n.x + n.w + GAP, y: n.y + k * (NODE_H + 20), ...size };
        if (k === 0) rightOf.add(right);
        candidates.push(right);
        candidates.push({ x: n.x, y: n.y + (k + 1) * (NODE_H + GAP), ...size });
      }
    }
    let wrap = false;
    for (const c of candidates) {
      if (!free(c)) continue;
      if (!lengthens(c)) return c;
      wrap = true;
      // just right of a neighbour, free but too far right: the row ends there (the spots
      // below the neighbour would turn it into a column)
      if (rightOf.has(c)) break;
    }
    const right = e ? e[2] + GAP : 0;
    const top = e ? e[1] : 0;
    if (e && (wrap || lengthens({ x: right, y: top, ...size }))) {
      for (let k = 0; ; k++) { // a new row, below everything, from the left
        const c = { x: e[0], y: e[3] + GAP + k * (NODE_H + 20), ...size };
        if (free(c)) return c;
      }
    }
    for (let k = 0; ; k++) {
      const c = { x: right, y: top + k * (NODE_H + 20), ...size };
      if (free(c)) return c;
    }
  }

  /** ELK's layered layout, left to right. When that is a long row (`tooLong` in `pane`), ELK
   * lays it out again with its graph wrapping (MULTI_EDGE: a cut may cross several edges,
   * as the edge back to the first state of a ring does), into rows of about the pane's
   * aspect, each read left to right, the next row below. Every other machine keeps the
   * first layout exactly (the first layout is the decision's only input). */
  private async elkLayout(def: MachineDef, nodes: string[], spawning: Set<string>, pane?: Pane): Promise<Map<string, Box>> {
    const names = new Set(nodes);
    const edges = def.transitions
      .map((t, i) => ({ id: `e${i}`, sources: [t.kind === "wildcard" ? WILDCARD : (t.source ?? "")], targets: [t.target] }))
      .filter((e) => names.has(e.sources[0]) && names.has(e.targets[0]) && e.sources[0] !== e.targets[0]);
    const graph = {
      id: "root",
      layoutOptions: {
        "elk.algorithm": "layered",
        "elk.direction": "RIGHT",
        "elk.spacing.nodeNode": "30",
        "elk.layered.spacing.nodeNodeBetweenLayers": "110",
        "elk.randomSeed": "1",
        "elk.separateConnectedComponents": "true",
      },
      children: nodes.map((n) => ({ id: n, width: nodeSize(n, spawning.has(n)).w, height: nodeSize(n, spawning.has(n)).h })),
      edges,
    };
    const read = (out: ElkNode) => {
      const boxes = new Map<string, Box>();
      for (const c of out.children ?? []) {
        boxes.set(c.id, { x: c.x ?? 0, y: c.y ?? 0, w: c.width ?? 80, h: c.height ?? NODE_H });
      }
      return boxes;
    };
    const boxes = read(await elk.layout(graph));
    if (!pane || !tooLong(boxes.values(), pane)) return boxes;
    const aspect = (pane.w / pane.h).toFixed(3);
    const wrapped = read(await elk.layout({
      ...graph,
      layoutOptions: {
        ...graph.layoutOptions,
        "elk.aspectRatio": aspect, // the rows' and the components' arrangement
        "elk.layered.wrapping.strategy": "MULTI_EDGE",
        // the edges that go back in the program's order of states are the ones reversed to
        // break cycles: the rows then read in that order, a ring from its first state
        "elk.layered.cycleBreaking.strategy": "MODEL_ORDER",
      },
    }));
    // kept only when it shows the states larger (wrapping cuts between layers only: a
    // machine long for other reasons may not gain)
    const before = fitView(boxes.values(), pane), after = fitView(wrapped.values(), pane);
    return after && before && after.k > before.k && wrapped.size === boxes.size ? wrapped : boxes;
  }
}
