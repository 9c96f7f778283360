/** The machine diagram (SVG): states as nodes, transitions as edges styled by kind, the active
 * state, the last fired transition fading over a second, ontime progress, pan and zoom.
 * Structure changes re-draw; live changes (active state, fired, timers) touch only what changed. */
import { EdgeCurves, type Curve } from "./edge-geometry";
import type { Box, Pane } from "./layout";
import { WILDCARD, diagramNodes, fitView } from "./layout";
import type { Fired, InstanceView, MachineDef, TransitionDef } from "./protocol";

const NS = "http://www.w3.org/2000/svg";
const FADE_MS = 1000;
/** A transition fired while the last fade is younger than this (ms) keeps that fade: at
 * 200 ms its ease-in has dimmed the edge to 94 % (a restarted one shows 100 %). */
const RESTART_MS = 200;
/** Below this zoom the drawing's small parts are not drawn (`lrp-far`, app.css): its texts
 * (13 px then under 1.7 px), label boxes, arrowheads (under 1.5 px), the unset breakpoint
 * dots and the edges' wide invisible click targets. Seen from that far they are specks at
 * most, and each is one more item the browser lays out, paints and sorts into layers at
 * every change: a 300-state machine fitted in the pane (zoom 0.009) has some 3,000 of them
 * besides its 600 node boxes and edge lines. */
export const FAR_SCALE = 0.13;

function el<K extends keyof SVGElementTagNameMap>(tag: K, attrs: Record<string, string | number> = {}, parent?: Element): SVGElementTagNameMap[K] {
  const node = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  if (parent) parent.appendChild(node);
  return node;
}

export type EdgeKind = "event" | "inline" | "ontime" | "eps" | "wildcard";

export function edgeKind(t: TransitionDef): EdgeKind {
  if (t.kind === "wildcard") return "wildcard";
  if (t.kind === "eps") return "eps";
  if (t.kind === "ontime") return "ontime";
  const inline = t.inline ?? (typeof t.trigger === "string" && t.trigger.startsWith("["));
  return inline ? "inline" : "event";
}

function shorten(text: string, max = 28): string {
  const flat = text.replace(/\s+/g, " ");
  return flat.length > max ? flat.slice(0, max - 1) + "…" : flat;
}

export function edgeLabel(t: TransitionDef, values: (name: string) => unknown): string {
  switch (edgeKind(t)) {
    case "eps": return "ε";
    case "ontime": {
      const v = t.ontime ?? t.trigger;
      if (typeof v === "string") {
        const now = values(v);
        return `${v}${typeof now === "number" ? ` (${now} ms)` : ""}`;
      }
      return `${v} ms`;
    }
    case "inline": return shorten(String(t.trigger ?? ""));
    default: return String(t.trigger ?? t.label);
  }
}

/** How many tiles each of the static drawing's two layers (edges, then nodes) is split into. */
const TILES = 16;

/** The tile of a node or edge, from its name alone: stable across edits, whatever the layout. */
function tileOf(key: string): number {
  let h = 2166136261;
  for (let i = 0; i < key.length; i++) h = Math.imul(h ^ key.charCodeAt(i), 16777619);
  return (h >>> 0) % TILES;
}

/**
 * The static drawing (nodes and edges), split into tiles: small SVG roots, one above the
 * other, each holding the nodes (or edges) whose name hashes to it. The browser repaints a
 * whole SVG root when anything inside it changes, so a keystroke that adds or renames a node
 * of a 300-state machine made it repaint 600 nodes and edges (some 8-17 ms of the page's main
 * thread, in the frame that shows the keystroke); now it repaints the one or two tiles that
 * hold what changed (1/16 of that).
 */
class Tiles {
  readonly host: HTMLDivElement;
  private layers: HTMLDivElement[];
  private made = new Map<string, { svg: SVGSVGElement; g: SVGGElement }>();
  private transform = "";
  private size: [string, string] = ["0", "0"];

  constructor(parent: HTMLElement, before: Element) {
    this.host = document.createElement("div");
    this.host.className = "lrp-diagram-tiles";
    this.layers = ["lrp-edges", "lrp-nodes"].map((name) => {
      const layer = document.createElement("div");
      layer.className = `lrp-diagram-layer ${name}`;
      this.host.appendChild(layer);
      return layer;
    });
    parent.insertBefore(this.host, before);
  }

  /** The group that holds `key`'s drawing in `layer` (0: edges, 1: nodes). */
  group(layer: 0 | 1, key: string): SVGGElement {
    const id = `${layer}:${tileOf(key)}`;
    let tile = this.made.get(id);
    if (!tile) {
      const svg = el("svg", { class: "lrp-diagram-tile", width: this.size[0], height: this.size[1] });
      const g = el("g", this.transform ? { transform: this.transform } : {}, svg);
      this.layers[layer].appendChild(svg);
      tile = { svg, g };
      this.made.set(id, tile);
    }
    return tile.g;
  }

  clear(): void {
    for (const tile of this.made.values()) tile.svg.remove();
    this.made.clear();
  }

  setTransform(t: string): void {
    this.transform = t;
    for (const tile of this.made.values()) tile.g.setAttribute("transform", t);
  }

  setSize(w: string, h: string): void {
    this.size = [w, h];
    for (const { svg } of this.made.values()) {
      if (svg.getAttribute("width") !== w) svg.setAttribute("width", w);
      if (svg.getAttribute("height") !== h) svg.setAttribute("height", h);
    }
  }
}

/** A drawn edge, with what its drawing was made from (its ends' boxes, bend and curve). */
interface EdgeView {
  t: TransitionDef; group: SVGGElement; title: SVGTitleElement; d: string; lx: number; ly: number; barWidth: number; sig: string;
  a: Box; b: Box; bend: number; curve: Curve; text: string;
}

/** Drawn the same way (the title, with the line, aside)? */
function sameEdge(x: TransitionDef, y: TransitionDef): boolean {
  return x.kind === y.kind && x.label === y.label && x.name === y.name && x.source === y.source && x.target === y.target
    && x.trigger === y.trigger && x.ontime === y.ontime && x.inline === y.inline;
}

function edgeTitle(t: TransitionDef): string {
  return `${t.kind}${t.name ? ` ${t.name}` : ""}: ${t.source ?? "*"} -> ${t.target} (line ${t.line}); click to set or clear a breakpoint`;
}

export interface DiagramHooks {
  /** A state node was clicked (after a drag, not called). */
  onState(state: string, def: MachineDef): void;
  /** A state's breakpoint dot was clicked. */
  onToggleState?(state: string, def: MachineDef): void;
  /** An edge (its line or its label) was clicked. */
  onToggleEdge?(t: TransitionDef): void;
}

/** What the breakpoints mark in the drawn machine, and what the run is paused at. */
export interface BreakpointMarks {
  state(name: string): boolean;
  edge(t: TransitionDef): boolean;
  hitState: string | null;
  hitEdge(t: TransitionDef): boolean;
}

export class Diagram {
  readonly svg: SVGSVGElement;
  private root: SVGGElement;
  private view = { x: 0, y: 0, k: 1 };
  private nodes = new Map<string, SVGGElement>();
  /** Every node shape drawn (states and the wildcard), with what it was drawn from: an edit
   * re-draws only the shapes whose drawing changed, so a keystroke in a 300-state machine
   * costs the browser one node's layout, not 300. */
  private shapes = new Map<string, { g: SVGGElement; title: SVGTitleElement; sig: string; box: Box; spawns: boolean; tip: string }>();
  private curves = new EdgeCurves();
  private tiles: Tiles;
  private edges: EdgeView[] = [];
  /** The drawn edges by the index of their transition in the machine drawn. */
  private edgeAt: (EdgeView | undefined)[] = [];
  private active: string | null = null;
  private def: MachineDef | null = null;
  private instancePath = "";
  private key = "";
  private boxes = new Map<string, Box>();
  /** The live parts (active box, timers) on an overlay layer: a few elements to repaint,
   * whatever the machine's size. */
  private overlay: SVGSVGElement;
  private overlayRoot: SVGGElement;
  /** The last fired transition, on a layer of its own whose opacity fades: the browser's
   * compositor runs that animation, so the fade costs the page's main thread no frame (a
   * fading path in the overlay cost a style recalc and a repaint at every frame, some 60 a
   * second while transitions fire). The layer's SVG is 1x1 px and lets its drawing
   * overflow: the layer is then only as big as the fired edge, which is all the compositor
   * redraws at each frame of the fade (a pane-sized one cost that thread twice as much). */
  private firedLayer: SVGSVGElement;
  private firedRoot: SVGGElement;
  private firedPath: SVGPathElement;
  private activeRect: SVGRectElement;
  /** The state the run is paused at (a breakpoint), outlined above the active box. */
  private hitRect: SVGRectElement;
  private bars = new Map<number, SVGRectElement>();
  private firedAnimation: Animation | null = null;

  constructor(private readonly host: HTMLElement, private readonly hooks: DiagramHooks) {
    this.svg = el("svg", { class: "lrp-diagram-svg" });
    this.svg.innerHTML = `<defs>${(["event", "inline", "ontime", "eps", "wildcard"] as const)
      .map((k) => `<marker id="arrow-${k}" class="lrp-arrow-${k}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z"/></marker>`)
      .join("")}</defs>`;
    this.root = el("g", {}, this.svg); // holds only the message of an empty diagram
    this.firedLayer = el("svg", { class: "lrp-diagram-fired", width: 1, height: 1 });
    this.firedRoot = el("g", {}, this.firedLayer);
    this.firedPath = el("path", { class: "lrp-edge-glow lrp-fired" }, this.firedRoot);
    this.overlay = el("svg", { class: "lrp-diagram-overlay" });
    // An empty rectangle the size of the pane: what the overlay draws then always spans the
    // same area, so the active box moving, a timer bar growing is a repaint of its layer; a
    // layer whose drawn area changes makes the browser sort the whole page into layers again
    // (Layerize: 0.9 ms a frame for 300 states, 0.1 ms with this).
    el("rect", { class: "lrp-overlay-extent", x: 0, y: 0, width: "100%", height: "100%", fill: "none" }, this.overlay);
    this.overlayRoot = el("g", {}, this.overlay);
    this.activeRect = el("rect", { class: "lrp-active-box", rx: 9, visibility: "hidden" }, this.overlayRoot);
    this.hitRect = el("rect", { class: "lrp-hit-box", rx: 12, visibility: "hidden" }, this.overlayRoot);
    host.append(this.svg, this.firedLayer, this.overlay);
    this.tiles = new Tiles(host, this.firedLayer);
    // A fixed pixel size, changed only when the pane really resizes: a size change makes the
    // browser lay out every text of the SVG again (seconds for a 1,000-state machine).
    const size = () => {
      const w = Math.floor(host.clientWidth), h = Math.floor(host.clientHeight);
      for (const svg of [this.svg, this.overlay]) {
        if (svg.getAttribute("width") !== String(w)) svg.setAttribute("width", String(w));
        if (svg.getAttribute("height") !== String(h)) svg.setAttribute("height", String(h));
      }
      this.tiles.setSize(String(w), String(h));
    };
    size();
    new ResizeObserver(size).observe(host);
    this.enablePanZoom();
  }

  get machinePath(): string | null {
    return this.def?.path ?? null;
  }

  /** Draws `def` as the machine of instance `instancePath`. `fit` re-centres the view. The
   * same machine drawn again (after an edit) keeps every node and edge whose drawing did
   * not change. */
  render(def: MachineDef, instancePath: string, boxes: Map<string, Box>, values: (name: string) => unknown, fit: boolean): void {
    const key = `${instancePath}|${def.path}`;
    if (this.active) this.nodes.get(this.active)?.setAttribute("data-active", "false");
    if (key !== this.key) {
      this.root.textContent = "";
      this.tiles.clear();
      this.shapes.clear();
      this.curves = new EdgeCurves();
      this.edges = [];
      this.edgeAt = [];
    }
    this.def = def;
    this.instancePath = instancePath;
    this.boxes = boxes;
    this.key = key;
    this.nodes.clear();
    this.active = null;
    this.drawEdges(def, boxes, values);
    this.firedAnimation?.cancel();
    this.firedAnimation = null;
    this.firedPath.setAttribute("d", "");
    this.activeRect.setAttribute("visibility", "hidden");
    this.hitRect.setAttribute("visibility", "hidden");
    for (const bar of this.bars.values()) bar.remove();
    this.bars.clear();
    const states = new Map(def.states.map((s) => [s.name, s]));
    const drawn = new Set<string>();
    for (const name of diagramNodes(def)) {
      const b = boxes.get(name);
      if (!b) continue;
      drawn.add(name);
      const state = states.get(name);
      const spawns = state ? state.machines.length > 0 || (state.spawns ?? []).length > 0 : false;
      let shape = this.shapes.get(name);
      if (!shape || shape.box !== b || shape.spawns !== spawns) { // the same box object: drawn from it
        const sig = `${b.x},${b.y},${b.w},${b.h}|${spawns}`;
        if (!shape || shape.sig !== sig) {
          shape?.g.remove();
          shape = { ...this.drawNode(name, b, spawns, this.tiles.group(1, name)), sig, box: b, spawns, tip: "" };
          this.shapes.set(name, shape);
        } else {
          shape.box = b;
          shape.spawns = spawns;
        }
      }
      const title = name === WILDCARD ? "every state (wildcard transitions start here)" : spawns
        ? `state ${name} (line ${state?.line}): spawns ${(state?.machines ?? []).map((m) => m.split("/").pop()).join(", ")}; click to open`
        : `state ${name} (line ${state?.line})`;
      if (shape.tip !== title) shape.title.textContent = shape.tip = title;
      if (name !== WILDCARD) this.nodes.set(name, shape.g);
    }
    for (const [name, shape] of this.shapes) {
      if (!drawn.has(name)) {
        shape.g.remove();
        this.shapes.delete(name);
      }
    }
    if (fit) this.fit();
    else this.applyView();
  }

  /** One node shape; its click reads the machine drawn now (`this.def`), so a shape kept
   * across edits never acts on an old definition. */
  private drawNode(name: string, b: Box, spawns: boolean, parent: SVGGElement): { g: SVGGElement; title: SVGTitleElement } {
    if (name === WILDCARD) {
      const g = el("g", { class: "lrp-wildcard-node" }, parent);
      el("circle", { cx: b.x + b.w / 2, cy: b.y + b.h / 2, r: b.w / 2 }, g);
      const t = el("text", { x: b.x + b.w / 2, y: b.y + b.h / 2 + 6, "text-anchor": "middle" }, g);
      t.textContent = "∗";
      return { g, title: el("title", {}, g) };
    }
    // Shapes at absolute coordinates, no `transform` on the group: a transform is a paint
    // property of its own for the browser, and 300 of them made every frame of the page
    // (the editor's too) re-layerize 300 paint chunks.
    const g = el("g", {
      class: "lrp-node" + (spawns ? " lrp-spawns" : ""),
      "data-lrp-state": `${this.instancePath}/${name}`,
      "data-active": "false",
    }, parent);
    const { x, y } = b;
    el("rect", { x, y, width: b.w, height: b.h, rx: 9 }, g);
    if (spawns) {
      el("rect", { class: "lrp-spawn-inner", x: x + 3, y: y + 3, width: b.w - 6, height: b.h - 6, rx: 7 }, g);
      const icon = el("text", { class: "lrp-spawn-icon", x: x + b.w - 18, y: y + b.h / 2 + 5, "text-anchor": "middle" }, g);
      icon.textContent = "⊞";
    }
    const label = el("text", { x: x + (spawns ? (b.w - 16) / 2 : b.w / 2), y: y + b.h / 2 + 5, "text-anchor": "middle" }, g);
    label.textContent = name;
    const title = el("title", {}, g);
    g.addEventListener("click", (ev) => {
      if ((ev as MouseEvent).detail >= 0 && !this.dragged && this.def) this.hooks.onState(name, this.def);
    });
    // the breakpoint dot, at the node's top-left corner, as an editor's gutter
    const dot = el("circle", { class: "lrp-bp-toggle", "data-lrp-breakpoint-toggle": "", cx: x + 1, cy: y + 1, r: 6 }, g);
    el("title", {}, dot).textContent = `breakpoint on entering ${name}: click to set or clear`;
    dot.addEventListener("click", (ev) => {
      ev.stopPropagation();
      if (!this.dragged && this.def) this.hooks.onToggleState?.(name, this.def);
    });
    return { g, title };
  }

  /** Same structure and instance as drawn now? Then only `update` is needed. */
  shows(def: MachineDef, instancePath: string): boolean {
    return this.key === `${instancePath}|${def.path}` && this.def === def;
  }

  private drawEdges(def: MachineDef, boxes: Map<string, Box>, values: (name: string) => unknown): void {
    const pairs = new Map<string, number>();
    const index = new Map<TransitionDef, number>();
    const count = (a: string, b: string) => `${a}\u0000${b}`;
    for (const t of def.transitions) {
      const s = t.kind === "wildcard" ? WILDCARD : t.source ?? WILDCARD;
      const k = count(s, t.target);
      index.set(t, pairs.get(k) ?? 0);
      pairs.set(k, (pairs.get(k) ?? 0) + 1);
    }
    this.curves.begin(boxes);
    // First the edges drawn as before at the same place in the list (same transition, same
    // boxes at both ends, same bend, a curve no change reached): kept without computing
    // anything, which after an edit is nearly all of them.
    const before = this.edges;
    const at = this.edgeAt;
    const made: (EdgeView | null)[] = [];
    const taken = new Set<EdgeView>();
    const ends = def.transitions.map((t, k) => {
      const s = t.kind === "wildcard" ? WILDCARD : t.source ?? WILDCARD;
      const a = boxes.get(s), b = boxes.get(t.target);
      if (!a || !b) return null;
      const n = pairs.get(count(s, t.target)) ?? 1;
      const reverse = s !== t.target && pairs.has(count(t.target, s));
      const i = index.get(t) ?? 0;
      const bend = (i - (n - 1) / 2) * 26 + (reverse ? 16 : 0);
      const prev = at[k];
      let kept: EdgeView | null = null;
      if (prev && prev.a === a && prev.b === b && prev.bend === bend && sameEdge(prev.t, t)) {
        const text = edgeKind(t) === "ontime" && typeof (t.ontime ?? t.trigger) === "string" ? edgeLabel(t, values) : prev.text;
        if (text === prev.text && this.curves.reuse(prev.curve)) kept = prev;
      }
      if (kept) {
        taken.add(kept);
        if (kept.t.line !== t.line) kept.title.textContent = edgeTitle(t);
        made[k] = { ...kept, t };
      } else made[k] = null;
      return { s, a, b, i, bend };
    });
    const old = new Map<string, EdgeView[]>();
    for (const e of before) {
      if (taken.has(e)) continue;
      const same = old.get(e.sig);
      if (same) same.push(e);
      else old.set(e.sig, [e]);
    }
    this.edges = [];
    this.edgeAt = [];
    def.transitions.forEach((t, k) => {
      const end = ends[k];
      if (!end) return;
      const done = made[k];
      if (done) {
        this.edges.push(done);
        this.edgeAt[k] = done;
        return;
      }
      const { s, a, b, i, bend } = end;
      const kind = edgeKind(t);
      const curve = this.curves.curve(s, t.target, a, b, bend, i);
      const geometry = curve.g;
      const text = edgeLabel(t, values);
      const title = edgeTitle(t);
      const sig = [kind, t.label, t.name, t.source, t.target, geometry.d, text].join("\u0000");
      const kept = old.get(sig)?.pop();
      if (kept) { // drawn the same: keep it (only its title, with the line, may change)
        if (kept.title.textContent !== title) kept.title.textContent = title;
        this.edges.push(this.edgeAt[k] = { ...kept, t, a, b, bend, curve, text });
        return;
      }
      const group = el("g", { class: `lrp-edge lrp-edge-${kind}`, "data-lrp-transition": t.label, "data-kind": kind },
        this.tiles.group(0, `${s}\u0000${t.target}`));
      el("path", { class: "lrp-edge-hit", d: geometry.d }, group); // a wide, invisible target
      el("path", { class: "lrp-edge-line", d: geometry.d, "marker-end": `url(#arrow-${kind})` }, group);
      group.addEventListener("click", () => { // the transition drawn now (a kept group outlives its def)
        const drawn = this.edges.find((e) => e.group === group);
        if (!this.dragged && drawn) this.hooks.onToggleEdge?.(drawn.t);
      });
      let barWidth = 0;
      if (text) {
        const w = text.length * 6.6 + 8;
        el("rect", { class: "lrp-edge-label-bg", x: geometry.lx - w / 2, y: geometry.ly - 10, width: w, height: 15, rx: 3 }, group);
        const label = el("text", { class: "lrp-edge-label", x: geometry.lx, y: geometry.ly + 1, "text-anchor": "middle" }, group);
        label.textContent = text;
        barWidth = w;
      }
      const tip = el("title", {}, group);
      tip.textContent = title;
      this.edges.push(this.edgeAt[k] = { t, group, title: tip, d: geometry.d, lx: geometry.lx, ly: geometry.ly, barWidth, sig, a, b, bend, curve, text });
    });
    for (const gone of old.values()) for (const e of gone) e.group.remove();
  }

  /** Live part: the active state, the last fired transition, ontime progress. Drawn on the
   * overlay layer only, so the (possibly huge) static drawing is never repainted for it. */
  update(instance: InstanceView | null, fired: Fired[], now = Infinity): void {
    const active = instance?.state ?? null;
    if (active !== this.active) {
      if (this.active) this.nodes.get(this.active)?.setAttribute("data-active", "false");
      if (active) this.nodes.get(active)?.setAttribute("data-active", "true");
      this.active = active;
      const b = active ? this.boxes.get(active) : undefined;
      if (b) {
        this.activeRect.setAttribute("x", String(b.x));
        this.activeRect.setAttribute("y", String(b.y));
        this.activeRect.setAttribute("width", String(b.w));
        this.activeRect.setAttribute("height", String(b.h));
        this.activeRect.removeAttribute("visibility");
      } else this.activeRect.setAttribute("visibility", "hidden");
    }
    let last: Fired | null = null;
    for (const f of fired) if (f.instance === this.instancePath) last = f;
    if (last) {
      const f = last;
      const edge = this.edges.find((e) => e.t.label === f.label && (e.t.kind === "wildcard" || e.t.source === f.from || f.from == null))
        ?? this.edges.find((e) => e.t.label === f.label);
      if (edge) {
        if (this.firedPath.getAttribute("d") !== edge.d) this.firedPath.setAttribute("d", edge.d);
        this.firedPath.setAttribute("data-lrp-fired", edge.t.label);
        const elapsed = Number.isFinite(now) ? Math.max(0, Math.min(FADE_MS, now - f.time_ms)) : 0;
        // The fade starts again only when the one running has faded visibly: each start
        // costs the page's main thread a frame of its own (the compositor reports when it
        // started the animation) and a style and layer update in the frame that starts it,
        // which with 20 transitions a second took 30 ms a second. The fired edge moves to
        // the new transition at once, at 94 % or more of a restarted fade's brightness.
        const age = this.firedAnimation?.currentTime;
        if (typeof age !== "number" || age - elapsed > RESTART_MS) {
          this.firedAnimation?.cancel();
          this.firedAnimation = this.firedLayer.animate([{ opacity: 1 }, { opacity: 0 }], { duration: FADE_MS, easing: "ease-in", fill: "forwards" });
          this.firedAnimation.currentTime = elapsed;
        }
      }
    }
    const timers = instance?.timers ?? [];
    const seen = new Set<number>();
    for (const timer of timers) {
      const e = this.edges.find((x) => x.t.id === timer.id);
      if (!e || !e.barWidth || timer.total_ms == null || timer.total_ms <= 0) continue;
      seen.add(timer.id);
      let bar = this.bars.get(timer.id);
      if (!bar) {
        bar = el("rect", { class: "lrp-timer-bar", x: e.lx - e.barWidth / 2, y: e.ly + 6, height: 3, width: 0 }, this.overlayRoot);
        this.bars.set(timer.id, bar);
      }
      const frac = Math.max(0, Math.min(1, timer.elapsed_ms / timer.total_ms));
      bar.setAttribute("width", (e.barWidth * frac).toFixed(1));
    }
    for (const [id, bar] of this.bars) {
      if (!seen.has(id)) {
        bar.remove();
        this.bars.delete(id);
      }
    }
  }

  /** Breakpoint markers (`data-breakpoint="true"` and a red dot) on states and edges, and
   * the state or edge the run is paused at (`data-breakpoint-hit="true"`). */
  showBreakpoints(marks: BreakpointMarks): void {
    const flag = (node: Element, name: string, on: boolean) => {
      if (on) node.setAttribute(name, "true");
      else if (node.hasAttribute(name)) node.removeAttribute(name);
    };
    for (const [name, g] of this.nodes) {
      flag(g, "data-breakpoint", marks.state(name));
      flag(g, "data-breakpoint-hit", marks.hitState === name);
    }
    const b = marks.hitState !== null ? this.boxes.get(marks.hitState) : undefined;
    if (b) {
      for (const [k, v] of Object.entries({ x: b.x - 5, y: b.y - 5, width: b.w + 10, height: b.h + 10 })) this.hitRect.setAttribute(k, String(v));
      this.hitRect.removeAttribute("visibility");
    } else this.hitRect.setAttribute("visibility", "hidden");
    for (const e of this.edges) {
      const on = marks.edge(e.t);
      flag(e.group, "data-breakpoint", on);
      flag(e.group, "data-breakpoint-hit", marks.hitEdge(e.t));
      const mark = e.group.querySelector(".lrp-bp-mark");
      if (on && !mark) {
        const x = e.barWidth ? e.lx - e.barWidth / 2 - 7 : e.lx;
        el("circle", { class: "lrp-bp-mark", cx: x, cy: e.ly - 2.5, r: 5 }, e.group);
      } else if (!on && mark) mark.remove();
    }
  }

  clear(message: string): void {
    this.def = null;
    this.key = "";
    this.nodes.clear();
    this.shapes.clear();
    this.edges = [];
    this.edgeAt = [];
    this.tiles.clear();
    this.root.textContent = "";
    const t = el("text", { x: 20, y: 30, class: "lrp-diagram-empty" }, this.root);
    t.textContent = message;
    this.view = { x: 0, y: 0, k: 1 };
    this.applyView();
  }

  /** The pane's size (px): a machine laid out anew is wrapped to its aspect (layout.ts). */
  pane(): Pane {
    return { w: this.host.clientWidth || 600, h: this.host.clientHeight || 400 };
  }

  fit(): void {
    const view = fitView(this.boxes.values(), this.pane());
    if (!view) return;
    this.view = view;
    this.applyView();
  }

  private far = false;

  private applyView(): void {
    const far = this.view.k < FAR_SCALE;
    if (far !== this.far) this.host.classList.toggle("lrp-far", this.far = far);
    const t = `translate(${this.view.x},${this.view.y}) scale(${this.view.k})`;
    // set only when it changed: every edit re-applies the view, and setting the root's
    // transform, even to the value it has, invalidates it for the browser
    if (this.root.getAttribute("transform") === t) return;
    this.root.setAttribute("transform", t);
    this.tiles.setTransform(t);
    this.firedRoot.setAttribute("transform", t);
    this.overlayRoot.setAttribute("transform", t);
  }

  private dragged = false;

  private enablePanZoom(): void {
    let start: { x: number; y: number; vx: number; vy: number } | null = null;
    // on the host: a press on a node or edge (in a tile, above this.svg) starts a drag too
    this.host.addEventListener("pointerdown", (ev) => {
      start = { x: ev.clientX, y: ev.clientY, vx: this.view.x, vy: this.view.y };
      this.dragged = false;
    });
    window.addEventListener("pointermove", (ev) => {
      if (!start) return;
      const dx = ev.clientX - start.x, dy = ev.clientY - start.y;
      if (Math.abs(dx) + Math.abs(dy) > 4) this.dragged = true;
      if (this.dragged) {
        this.view.x = start.vx + dx;
        this.view.y = start.vy + dy;
        this.applyView();
      }
    });
    window.addEventListener("pointerup", () => { start = null; });
    const zoom = (ev: WheelEvent) => {
      const r = this.svg.getBoundingClientRect();
      const px = ev.clientX - r.left, py = ev.clientY - r.top;
      const f = Math.exp(-ev.deltaY * 0.0015);
      const k = Math.max(0.05, Math.min(4, this.view.k * f));
      const g = k / this.view.k;
      this.view = { k, x: px - (px - this.view.x) * g, y: py - (py - this.view.y) * g };
      this.applyView();
    };
    // The wheel zooms, and its default (the page zooming on a pinch or ctrl+wheel) is
    // prevented by a listener that is there only while the pointer is over the diagram. A
    // wheel listener that may prevent the default makes the browser record a hit-test
    // rectangle for every element painted inside its element, and sort them into the
    // page's wheel region whenever it sorts the page into layers (Layerize), which every
    // frame that repaints something does: with 300 states, some 0.3 ms a frame (Chromium
    // traces), the editor's frames too, for nothing while the pointer is elsewhere.
    let blocking = false;
    const wheel = (ev: WheelEvent) => {
      ev.preventDefault();
      zoom(ev);
    };
    const block = () => {
      if (blocking) return;
      blocking = true;
      this.host.addEventListener("wheel", wheel, { passive: false });
    };
    this.host.addEventListener("pointerenter", block);
    this.host.addEventListener("pointerleave", () => {
      blocking = false;
      this.host.removeEventListener("wheel", wheel);
    });
    // a wheel before any pointer move (the page opened under the pointer): zoom, and
    // prevent the default from then on
    this.host.addEventListener("wheel", (ev) => {
      if (blocking) return;
      zoom(ev);
      block();
    }, { passive: true });
  }
}
