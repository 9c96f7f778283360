/** The curves of a machine diagram's edges: quadratic curves between node boxes that bend
 * around the other nodes, self loops, and a cache that keeps them across edits. */
import type { Box } from "./layout";

export interface Geometry { d: string; lx: number; ly: number }

/** Curves avoid other nodes in machines of up to this many nodes (bigger ones keep the
 * plain bend). */
const AVOID_UP_TO = 400;
/** How far (px) around its ends a curve looks for nodes to avoid. */
const REACH = 200;

function centre(b: Box): [number, number] { return [b.x + b.w / 2, b.y + b.h / 2]; }

/** Where the ray from the centre of `b` towards (tx, ty) leaves the box. */
function clip(b: Box, tx: number, ty: number): [number, number] {
  const [cx, cy] = centre(b);
  const dx = tx - cx, dy = ty - cy;
  if (dx === 0 && dy === 0) return [cx, cy];
  const sx = dx !== 0 ? (b.w / 2 + 2) / Math.abs(dx) : Infinity;
  const sy = dy !== 0 ? (b.h / 2 + 2) / Math.abs(dy) : Infinity;
  const s = Math.min(sx, sy);
  return [cx + dx * s, cy + dy * s];
}

function curve(a: Box, b: Box, bend: number): Geometry & { c: number[] } {
  const [ax, ay] = centre(a), [bx, by] = centre(b);
  const mx = (ax + bx) / 2, my = (ay + by) / 2;
  const len = Math.hypot(bx - ax, by - ay) || 1;
  const nx = -(by - ay) / len, ny = (bx - ax) / len;
  const cx = mx + nx * bend * 2, cy = my + ny * bend * 2;
  const [sx, sy] = clip(a, cx, cy);
  const [ex, ey] = clip(b, cx, cy);
  const lx = 0.25 * sx + 0.5 * cx + 0.25 * ex, ly = 0.25 * sy + 0.5 * cy + 0.25 * ey;
  return { d: `M${sx.toFixed(1)},${sy.toFixed(1)} Q${cx.toFixed(1)},${cy.toFixed(1)} ${ex.toFixed(1)},${ey.toFixed(1)}`, lx, ly, c: [sx, sy, cx, cy, ex, ey] };
}

/** How close (px) to a box a curve's sample counts as passing through it. */
const MARGIN = 4;

/** The node boxes bucketed by 200-pixel cells of their extent widened by MARGIN: the boxes a
 * point of a curve may lie in are those of its one cell. */
class BoxGrid {
  static readonly CELL = 200;
  private cells = new Map<number, [string, Box][]>();
  constructor(readonly boxes: Map<string, Box>) {
    const c = BoxGrid.CELL;
    for (const entry of boxes) {
      const b = entry[1];
      for (let i = Math.floor((b.x - MARGIN) / c); i <= Math.floor((b.x + b.w + MARGIN) / c); i++) {
        for (let j = Math.floor((b.y - MARGIN) / c); j <= Math.floor((b.y + b.h + MARGIN) / c); j++) {
          const key = BoxGrid.key(i, j);
          const cell = this.cells.get(key);
          if (cell) cell.push(entry);
          else this.cells.set(key, [entry]);
        }
      }
    }
  }
  private static key(i: number, j: number): number { return (i + 0x8000) * 0x10000 + (j + 0x8000); }
  /** The boxes near (x, y): all those that may hold it. */
  at(x: number, y: number): [string, Box][] | undefined {
    return this.cells.get(BoxGrid.key(Math.floor(x / BoxGrid.CELL), Math.floor(y / BoxGrid.CELL)));
  }
}

/** How many boxes other than `from`'s and `to`'s, of those overlapping `area`, the quadratic
 * curve passes through (within MARGIN), sampled at 11 points: each point looks in its one
 * cell of the grid, so a curve across a 300-state machine tests a few boxes, not 300. */
function hits(g: Geometry & { c: number[] }, grid: BoxGrid, area: Area, from: string, to: string): number {
  const [sx, sy, cx, cy, ex, ey] = g.c;
  const found: Box[] = [];
  for (let k = 1; k < 12; k++) {
    const t = k / 12, u = 1 - t;
    const x = u * u * sx + 2 * u * t * cx + t * t * ex, y = u * u * sy + 2 * u * t * cy + t * t * ey;
    const cell = grid.at(x, y);
    if (!cell) continue;
    for (let i = 0; i < cell.length; i++) {
      const o = cell[i][1];
      if (!(x > o.x - MARGIN && x < o.x + o.w + MARGIN && y > o.y - MARGIN && y < o.y + o.h + MARGIN)) continue;
      const name = cell[i][0];
      if (name !== from && name !== to && !found.includes(o) && within(o, area)) found.push(o);
    }
  }
  return found.length;
}

/** Where the curve between a and b looks for nodes in its way. */
function reach(a: Box, b: Box): Area {
  const [ax, ay] = centre(a), [bx, by] = centre(b);
  return [Math.min(ax, bx) - REACH, Math.min(ay, by) - REACH, Math.max(ax, bx) + REACH, Math.max(ay, by) + REACH];
}

/** The curve from a to b with the smallest extra bend that crosses no other node (checked
 * for machines of up to AVOID_UP_TO nodes). */
export function avoiding(a: Box, b: Box, bend: number, from: string, to: string, grid: BoxGrid): Geometry {
  const first = curve(a, b, bend);
  if (grid.boxes.size > AVOID_UP_TO) return first;
  const area = reach(a, b);
  const firstHits = hits(first, grid, area, from, to);
  if (firstHits === 0) return first;
  let best = first, bestHits = firstHits;
  for (const extra of [30, 60, 90, 130, 180]) {
    for (const sign of [1, -1]) {
      const g = curve(a, b, bend + sign * extra);
      const h = hits(g, grid, area, from, to);
      if (h === 0) return g;
      if (h < bestHits) { best = g; bestHits = h; }
    }
  }
  return best;
}

export function selfLoop(b: Box, i: number): Geometry {
  const r = 16 + i * 10;
  const x0 = b.x + b.w * 0.3, x1 = b.x + b.w * 0.7, y = b.y;
  return { d: `M${x0},${y} C${x0 - r},${y - 2.5 * r} ${x1 + r},${y - 2.5 * r} ${x1},${y}`, lx: (x0 + x1) / 2, ly: y - 1.9 * r - 4 };
}

const boxKey = (b: Box) => `${b.x},${b.y},${b.w},${b.h}`;
const sameBox = (a: Box, b: Box) => a.x === b.x && a.y === b.y && a.w === b.w && a.h === b.h;

type Area = [number, number, number, number];
/** A curve as cached: `stale` once a drawing forgot it (a box within its reach changed). */
export interface Curve { g: Geometry; reach: Area | null; key: string; stale?: boolean }

/** Does box `o` overlap the area (as `BoxGrid.near` counts it)? */
const within = (o: Box, [x0, y0, x1, y1]: Area) => !(o.x + o.w < x0 || o.x > x1 || o.y + o.h < y0 || o.y > y1);

/** The curves of one machine's drawing, kept across edits. A curve depends on its two
 * boxes, its bend and the boxes within its reach, so a new drawing forgets only the curves
 * whose reach holds a box that was added, moved, resized or removed: a keystroke in a
 * 300-state machine recomputes the few curves near the node it changed, not 300. */
export class EdgeCurves {
  private kept = new Map<string, Curve>();
  private used = new Map<string, Curve>();
  private boxes = new Map<string, Box>();
  private grid: BoxGrid | null = null;

  /** Start a drawing of the nodes at `boxes`. */
  begin(boxes: Map<string, Box>): void {
    const changed: Box[] = [];
    for (const [name, b] of boxes) {
      const old = this.boxes.get(name);
      if (!old || old !== b && !sameBox(old, b)) {
        changed.push(b);
        if (old) changed.push(old);
      }
    }
    for (const [name, old] of this.boxes) if (!boxes.has(name)) changed.push(old);
    const last = this.used; // the curves of the last drawing; older ones are forgotten
    for (const c of this.kept.values()) if (!last.has(c.key)) c.stale = true;
    if ((boxes.size > AVOID_UP_TO) !== (this.boxes.size > AVOID_UP_TO)) {
      for (const c of last.values()) c.stale = true;
      last.clear();
    } else if (changed.length) {
      for (const [key, c] of last) {
        const r = c.reach;
        if (r && changed.some((o) => within(o, r))) {
          c.stale = true;
          last.delete(key);
        }
      }
    }
    this.kept = last;
    this.used = new Map();
    this.boxes = new Map(boxes);
    this.grid = null;
  }

  /** The curve of the `i`th edge from `from` (box a) to `to` (box b), bending `bend`. */
  curve(from: string, to: string, a: Box, b: Box, bend: number, i: number): Curve {
    const key = from === to ? `${from}\u0000${i}\u0000${boxKey(a)}` : `${from}\u0000${to}\u0000${bend}\u0000${boxKey(a)}\u0000${boxKey(b)}`;
    const known = this.used.get(key) ?? this.kept.get(key);
    if (known) {
      this.used.set(key, known);
      return known;
    }
    let made: Curve;
    if (from === to) made = { g: selfLoop(a, i), reach: null, key };
    else {
      this.grid ??= new BoxGrid(this.boxes);
      made = { g: avoiding(a, b, bend, from, to, this.grid), reach: reach(a, b), key };
    }
    this.used.set(key, made);
    return made;
  }

  /** Keeps `c`, a curve of the last drawing, in this one if no change reached it (the same
   * ends, the same bend: the caller checks those). */
  reuse(c: Curve): boolean {
    if (c.stale || !this.kept.has(c.key) && !this.used.has(c.key)) return false;
    this.used.set(c.key, c);
    return true;
  }
}
