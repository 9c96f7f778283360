/** The page of `lrp edit`: connects to the server (docs/protocol.md) and wires the panes. */
import "./app.css";
import { AfterDraw, HOLD_MS } from "./after-draw";
import { PageBreakpoints, hitsEdge } from "./breakpoints";
import { Connection } from "./connection";
import { Controls } from "./controls";
import { Diagram } from "./diagram";
import { ProgramEditor } from "./editor";
import { LayoutStore, type Box } from "./layout";
import { Notifier } from "./notify";
import { enableSplitters } from "./panes";
import type { BreakpointHit, CheckMsg, Fired, HelloMsg, InstanceView, MachineDef, ServerMsg, StateMsg, UpdateMsg } from "./protocol";
import { PROTOCOL_VERSION, applyProgramDelta } from "./protocol";
import { SimView } from "./sim";
import { MachineTree } from "./tree";
import { VariablesPane } from "./variables";

const $ = (id: string) => document.getElementById(id)!;

interface Page {
  clientId: string | null;
  textVersion: number;
  lastEditSeq: number;
  /** The `program_version` of `machines`. */
  programVersion: number;
  machines: Map<string, MachineDef>;
  instances: InstanceView[];
  selected: string | null;
  /** Machine path of the selection, kept while its instance is gone (e.g. not spawned now). */
  selectedMachine: string | null;
  fired: Fired[];
  status: StateMsg | null;
  structureDirty: boolean;
  fit: boolean;
  sim: boolean;
}

const page: Page = {
  clientId: null, textVersion: 0, lastEditSeq: 0, programVersion: 0, machines: new Map(), instances: [], selected: null,
  selectedMachine: null, fired: [], status: null, structureDirty: true, fit: true, sim: false,
};

/** Measurements for tests and benchmarks (read through `window.lrpPage`). */
const probe = {
  diagramRenders: 0, lastDiagramRender: 0, renderMs: 0, programAt: 0, editSent: 0, fired: {} as Record<string, number>,
  /** How many `program_delta`s were applied, and the machines the page has now. */
  programDeltas: 0, machines: () => [...page.machines.values()],
  /** How many times the editor handed diagnostics to CodeMirror. */
  diagnosticsSet: () => editor.diagnosticsSet,
};
(window as unknown as { lrpPage: unknown }).lrpPage = probe;
/** Where a keystroke's time goes (bench/page_bench.py): when this page's edit was answered
 * by its `check`, and when the browser had drawn the frame holding the new diagram. */
const latency = { checkAt: 0, paintedAt: 0 };
(window as unknown as { lrpLatency: unknown }).lrpLatency = latency;

const conn = new Connection(receive, (open) => {
  if (!open) {
    live.status = null; // a state shown after this (one held for a keystroke too) would hide that the page is offline
    controls.disconnected();
  }
});

/**
 * The notices that had arrived when each of this page's edits in flight was sent (by its
 * `seq`). An applied update clears the gutter's markers of older programs, but the server may
 * send a notification of the new program (a block failing in its first step) before the
 * update itself: only what arrived before the edit was sent is certainly old.
 */
const noticeMarks = new Map<number, number>();
let lastAnswered = 0; // the newest edit of this page that a `check` answered

function clearOldNotices(): void {
  const mark = noticeMarks.size ? Math.min(...noticeMarks.values()) : editor.noticeMark();
  editor.clearNotices(mark);
  for (const seq of noticeMarks.keys()) if (seq < lastAnswered) noticeMarks.delete(seq);
}

/**
 * While a keystroke's diagram is on its way (from its edit going out until that diagram was
 * painted, at most HOLD_MS), the live views wait: the machine tree, the variables, the status
 * line, the simulator view and the diagram's active state, fired transition and timers. The
 * frames of the keystroke then hold only the editor's and the diagram's work (at 30 state
 * and simulator messages a second, about half of those frames also redrew them: some 5 ms of
 * the page's main thread each). What arrived meanwhile is shown in the frame after.
 * `status` is the newest state not shown yet, whether the views are held or not: one field,
 * so losing the connection drops it wherever it waits.
 */
const live = { held: false, timer: 0, status: null as StateMsg | null };

function holdLive(): void {
  if (live.held) return; // typing on: the views still catch up every HOLD_MS
  live.held = sim.hold = true;
  live.timer = window.setTimeout(releaseLive, HOLD_MS);
}

function releaseLive(): void {
  if (!live.held) return;
  live.held = sim.hold = false;
  window.clearTimeout(live.timer);
  schedule();
}

function showStatus(s: StateMsg): void {
  controls.showState(s, (line) => { if (line != null) editor.goTo(line); });
}

const editor = new ProgramEditor($("lrp-editor"), {
  onEdit(text) {
    holdLive();
    afterDraw.expect(); // its update (and check) wait for its diagram, if one comes
    probe.editSent = performance.now();
    const seq = conn.send({ type: "edit", text, base_version: page.textVersion });
    if (seq) {
      page.lastEditSeq = seq;
      noticeMarks.set(seq, editor.noticeMark());
    }
  },
});

const notifier = new Notifier($("lrp-toasts"), $("lrp-log"), (line, column) => editor.goTo(line, column));
const layouts = new LayoutStore();
const breakpoints = new PageBreakpoints();
let pausedAt: BreakpointHit[] = [];
let marked = ""; // what the diagram's breakpoint markers show now
let crumbsOf: string | null = null; // the selection the breadcrumbs show
/** A keystroke's diagnostics and update summary wait for its diagram (after-draw.ts). */
const afterDraw = new AfterDraw();
const diagram = new Diagram($("lrp-diagram"), {
  onToggleState(state, def) {
    const { add, where } = breakpoints.toggleState(currentInstance(), def, state);
    conn.send({ type: add ? "add_breakpoint" : "remove_breakpoint", where });
  },
  onToggleEdge(t) {
    const { add, where } = breakpoints.toggleEdge(t);
    conn.send({ type: add ? "add_breakpoint" : "remove_breakpoint", where });
  },
  onState(state, def) {
    const s = def.states.find((x) => x.name === state);
    if (!s) return;
    const child = s.machines[0] ?? null;
    if (child) {
      const path = `${currentInstance()}/${state}/${child.split("/").pop()}`;
      const live = page.instances.find((i) => i.parent === currentInstance() && s.machines.includes(i.machine));
      select(live ? live.path : path, live ? live.machine : child);
    } else {
      editor.goTo(s.line);
    }
  },
});
const tree = new MachineTree($("lrp-tree"), (path) => select(path, null));
const pendingSets = new Map<number, { done: (e: string | null) => void; timer: number }>();
const variables = new VariablesPane($("lrp-vars"), {
  set(scope, name, literal, done) {
    const seq = conn.send({ type: "set_variable", scope, name, literal });
    if (!seq) return done("not connected");
    // Answered by `variable_set` or an `error`; no answer at all (connection lost) frees the input.
    const timer = window.setTimeout(() => { pendingSets.delete(seq); done("no answer from the server"); }, 10_000);
    pendingSets.set(seq, { done, timer });
  },
});
const controls = new Controls($("lrp-controls"), $("lrp-footer"), {
  command: (action) => conn.send({ type: "command", action }),
  delay: (ms) => conn.send({ type: "delay", ms }),
  speed: (factor) => conn.send({ type: "speed", factor }),
});
const sim = new SimView($("lrp-sim"));
$("lrp-fit").addEventListener("click", () => diagram.fit());
enableSplitters(document.body);

function currentInstance(): string {
  return page.selected ?? "";
}

function select(path: string, machine: string | null): void {
  const live = page.instances.find((i) => i.path === path);
  page.selected = path;
  page.selectedMachine = live?.machine ?? machine ?? page.selectedMachine;
  page.structureDirty = true;
  page.fit = true;
  schedule();
}

/** Keep a selection that still makes sense; otherwise the first root machine. */
function fixSelection(): void {
  const live = page.selected ? page.instances.find((i) => i.path === page.selected) : undefined;
  if (live) {
    if (live.machine !== page.selectedMachine) {
      page.selectedMachine = live.machine;
      page.structureDirty = true;
    }
    return;
  }
  if (page.selected && page.selectedMachine && page.machines.has(page.selectedMachine)) return;
  const root = page.instances.find((i) => i.parent === null);
  const next = root?.path ?? null;
  if (next !== page.selected) {
    page.selected = next;
    page.selectedMachine = root?.machine ?? null;
    page.structureDirty = true;
    page.fit = true;
  }
}

let frameQueued = false;
function schedule(): void {
  if (frameQueued) return;
  frameQueued = true;
  requestAnimationFrame(render);
}

function values(name: string): unknown {
  return variables.lookup(page.selected, page.instances, name);
}

function render(): void {
  frameQueued = false;
  if (live.held && !page.structureDirty) return; // releaseLive() schedules the frame
  if (page.structureDirty) drawStructure(true);
  if (live.held) return;
  if (live.status) showStatus(live.status);
  live.status = null;
  fixSelection();
  const instance = page.instances.find((i) => i.path === page.selected) ?? null;
  diagram.update(instance, page.fired, page.status?.time_ms ?? Infinity);
  markBreakpoints();
  page.fired = [];
  tree.render(page.instances, page.selected);
  variables.render(page.selected, page.instances);
  const scope = page.selected ? `in scope of ${page.selected}` : "";
  const scopeEl = $("lrp-var-scope");
  if (scopeEl.textContent !== scope) scopeEl.textContent = scope; // a new text node (and layout) otherwise, every frame
}

/** Run `job` in a task after the browser painted the frame that shows what was drawn now:
 * from inside a frame (`requestAnimationFrame`), a task queued now runs after that frame's
 * style, layout and paint; from outside one, the task is queued from the next frame. */
function afterPaint(inFrame: boolean): (job: () => void) => void {
  return (job) => {
    if (inFrame) setTimeout(job, 0);
    else requestAnimationFrame(() => setTimeout(job, 0));
  };
}

/** Draw the selected machine's diagram (and the breadcrumbs) from the current structure.
 * `inFrame`: called from a frame (`render`) rather than from a message's task. */
function drawStructure(inFrame: boolean): void {
  page.structureDirty = false;
  fixSelection();
  const def = page.selectedMachine ? page.machines.get(page.selectedMachine) : undefined;
  const instance = page.instances.find((i) => i.path === page.selected) ?? null;
  if (!def || page.selected === null) {
    diagram.clear(page.machines.size ? "no machine instance is running" : "nothing runs yet: the program has not parsed");
    afterDraw.flush();
  } else {
    const laid = layouts.layout(def, diagram.pane());
    const draw = (boxes: Map<string, Box>, painted: (job: () => void) => void) => {
      const t0 = performance.now();
      diagram.render(def, page.selected!, boxes, values, page.fit);
      // nodes drawn anew carry no markers: with none set, the ones kept need no visit either
      if (breakpoints.list.length || pausedAt.length) marked = "";
      markBreakpoints();
      page.fit = false;
      diagram.update(instance, []);
      probe.diagramRenders++;
      probe.lastDiagramRender = performance.now();
      probe.renderMs = probe.lastDiagramRender - t0;
      painted(() => { latency.paintedAt = performance.now(); releaseLive(); });
      afterDraw.drawn(painted);
    };
    if (laid instanceof Promise) {
      const want = def;
      laid.then((boxes) => {
        if (page.machines.get(want.path) === want && page.selectedMachine === want.path) draw(boxes, afterPaint(false));
      });
    } else draw(laid, afterPaint(inFrame));
  }
  renderCrumbs();
}

/** Breakpoint markers and the hit the run is paused at, redrawn only when they changed. */
function markBreakpoints(): void {
  const def = page.selectedMachine ? page.machines.get(page.selectedMachine) : undefined;
  const instance = page.selected;
  if (!def || instance === null || diagram.machinePath !== def.path) return;
  const key = JSON.stringify([instance, def.path, breakpoints.list, pausedAt.map((h) => [h.breakpoint, h.step])]);
  if (key === marked) return;
  marked = key;
  const hit = pausedAt.find((h) => h.kind === "state" && h.instance === instance);
  diagram.showBreakpoints({
    state: (name) => breakpoints.onState(instance, def, name) !== null,
    edge: (t) => breakpoints.onEdge(t) !== null,
    hitState: hit?.state ?? null,
    hitEdge: (t) => pausedAt.some((h) => hitsEdge(h, instance, t)),
  });
}

function renderCrumbs(): void {
  if (page.selected === crumbsOf) return;
  crumbsOf = page.selected;
  const host = $("lrp-crumbs");
  host.textContent = "";
  if (!page.selected) return;
  const segs = page.selected.split("/");
  for (let i = 0; i < segs.length; i += 2) {
    const path = segs.slice(0, i + 1).join("/");
    if (i > 0) {
      const sep = document.createElement("span");
      sep.className = "lrp-crumb-sep";
      sep.textContent = ` › ${segs[i - 1]} › `;
      host.appendChild(sep);
    }
    const a = document.createElement("button");
    a.className = "lrp-crumb";
    a.textContent = segs[i];
    a.addEventListener("click", () => select(path, null));
    host.appendChild(a);
  }
}

function showCheck(c: CheckMsg): void {
  editor.showDiagnostics(c.diagnostics);
  const banner = $("lrp-banner");
  const err = c.diagnostics.find((d) => d.severity === "error");
  if (!c.ok && err) {
    banner.hidden = false;
    banner.className = "lrp-banner error";
    banner.textContent = `Syntax error at ${err.line}:${err.column}: ${err.message}. ` +
      (page.machines.size ? "The last good program keeps running." : "Nothing runs until the program parses.");
    banner.onclick = () => editor.goTo(err.line, err.column);
  } else {
    banner.hidden = true;
  }
}

function showUpdate(u: UpdateMsg, toast: boolean): void {
  controls.showUpdate(u);
  if (toast && (u.applied || u.reason)) {
    const detail = [...u.added.map((a) => `+ ${a}`), ...u.removed.map((r) => `− ${r}`), ...u.changed.map((c) => `~ ${c}`)];
    notifier.add([{
      kind: u.restarted ? "restarted" : u.applied ? "update" : "update-refused",
      severity: u.restarted || !u.applied ? "warning" : "info",
      message: [u.summary, u.reason && !u.summary.includes(u.reason) ? u.reason : null, detail.slice(0, 4).join(", ")].filter(Boolean).join(" — "),
      file: null, line: null, column: null,
    }], true);
  }
}

function applyState(s: StateMsg): void {
  if (s.full) variables.reset();
  if (s.instances) {
    page.instances = s.instances;
    variables.dropScopesExcept(new Set(s.instances.map((i) => i.path)));
  } else if (page.status) {
    // instances unchanged: timers advance with interpreter time
    const dt = s.time_ms - page.status.time_ms;
    if (dt > 0) for (const i of page.instances) for (const t of i.timers) t.elapsed_ms += dt;
  }
  variables.apply(s.variables ?? {}, s.full, s.time_ms);
  if (s.fired) page.fired.push(...s.fired);
  for (const f of s.fired ?? []) probe.fired[`${f.instance} ${f.label}`] = (probe.fired[`${f.instance} ${f.label}`] ?? 0) + 1;
  const hits = s.paused_at ?? [];
  const first = hits[0];
  if (first && !pausedAt.some((h) => h.step === first.step) && page.selected !== first.instance
      && (s.instances ?? page.instances).some((i) => i.path === first.instance)) {
    select(first.instance, null); // show where the run stopped
  }
  pausedAt = hits;
  page.status = s;
  live.status = s; // in the frame, with the other live views (one layout for all of them)
  schedule();
}

function receive(msg: ServerMsg): void {
  switch (msg.type) {
    case "hello": return hello(msg);
    case "text":
      if (msg.client_id !== page.clientId || msg.origin === "disk") {
        page.textVersion = msg.text_version;
        editor.setText(msg.text);
      }
      return;
    case "check": {
      const mine = msg.in_reply_to !== null && msg.in_reply_to === page.lastEditSeq;
      if (mine && !msg.applied) { // no diagram is coming: a syntax error is underlined at once
        afterDraw.flush();
        releaseLive();
      }
      if (msg.in_reply_to !== null && noticeMarks.has(msg.in_reply_to)) {
        lastAnswered = Math.max(lastAnswered, msg.in_reply_to);
        if (!msg.applied) noticeMarks.delete(msg.in_reply_to); // no update comes of it
      }
      if (mine) latency.checkAt = performance.now();
      page.textVersion = Math.max(page.textVersion, msg.text_version);
      if (msg.in_reply_to === null ? editor.pending : !mine) return;
      // An applied edit's check comes after its `program`: its warnings wait for the paint
      // of that diagram (afterDraw), if it is not painted yet.
      afterDraw.run("check", () => showCheck(msg));
      return;
    }
    case "program_delta": {
      const machines = msg.base_version === page.programVersion ? applyProgramDelta(page.machines, msg.machines) : null;
      if (!machines) { // not the program this page has (never expected): start again from a hello
        conn.reconnect();
        return;
      }
      probe.programDeltas++;
      return showProgram(msg.program_version, machines);
    }
    case "program":
      return showProgram(msg.program_version, msg.machines);
    case "state": return applyState(msg);
    case "notifications":
      notifier.add(msg.items, true);
      editor.addNotices(msg.items);
      return;
    case "update":
      if (msg.applied) clearOldNotices(); // at once, not with the held summary
      afterDraw.run(`update ${msg.program_version} ${msg.text_version}`, () => showUpdate(msg, true));
      if (msg.program_version <= page.programVersion) { // no program is coming
        afterDraw.flush();
        releaseLive();
      }
      return;
    case "breakpoints":
      breakpoints.set(msg.breakpoints);
      schedule();
      return;
    case "breakpoint_hit":
      notifier.add([{ kind: "breakpoint", severity: "info", message: `${msg.breakpoint} hit: ${msg.message ?? ""} (step ${msg.step})`, instance: msg.instance, file: null, line: null }], true);
      return;
    case "sim": sim.push(msg); return;
    case "saved": {
      const el = $("lrp-save");
      el.className = "lrp-save " + (msg.ok ? "ok" : "failed");
      el.textContent = msg.ok ? "saved" : `not saved: ${msg.error ?? "error"}`;
      el.title = msg.path ?? "";
      if (!msg.ok) notifier.add([{ kind: "write-failed", severity: "error", message: `could not save ${msg.path}: ${msg.error}`, file: null, line: null }], false);
      if (msg.conflict_file) notifier.add([{ kind: "conflict", severity: "warning", message: `the file changed on disk too: the disk version is kept, this page's text was saved as ${msg.conflict_file}`, file: null, line: null }], false);
      return;
    }
    case "variable_set": {
      const pending = pendingSets.get(msg.in_reply_to);
      if (pending) {
        window.clearTimeout(pending.timer);
        pendingSets.delete(msg.in_reply_to);
        pending.done(null);
      }
      return;
    }
    case "error": {
      const pending = msg.in_reply_to != null ? pendingSets.get(msg.in_reply_to) : undefined;
      if (pending) {
        window.clearTimeout(pending.timer);
        pendingSets.delete(msg.in_reply_to!);
        pending.done(msg.message);
        return;
      }
      if (msg.code === "stale") { // the newer text is on its way: no diagram comes of it
        if (msg.in_reply_to === page.lastEditSeq) { afterDraw.flush(); releaseLive(); }
        return;
      }
      notifier.add([{ kind: msg.code, severity: "warning", message: msg.message, file: null, line: null }], true);
      return;
    }
    default:
      return;
  }
}

function showProgram(version: number, machines: MachineDef[]): void {
  probe.programAt = performance.now();
  page.programVersion = version;
  page.machines = new Map(machines.map((m) => [m.path, m]));
  // Drawn now, in this message's task, rather than in the next frame: the frame then
  // has only the browser's style, layout and paint of it to do (the SVG work of a
  // 300-state machine, some 5 ms, is done while waiting for that frame). The live
  // parts follow in the frame, unless held for this diagram.
  drawStructure(false);
  if (!live.held) schedule();
}

function hello(h: HelloMsg): void {
  page.clientId = h.client_id;
  // a keystroke's `program` as what changed (a few hundred bytes, not 58 kB for 300 states)
  if (h.program_deltas) conn.send({ type: "program_deltas" });
  if (h.protocol !== PROTOCOL_VERSION) {
    notifier.add([{ kind: "protocol", severity: "warning", message: `the server speaks protocol ${h.protocol}, this page ${PROTOCOL_VERSION}: reload the page`, file: null, line: null }], true);
  }
  breakpoints.set(h.breakpoints ?? []);
  page.textVersion = h.text_version;
  $("lrp-file").textContent = h.file;
  document.title = `${h.file.split("/").pop()} · lrp edit`;
  editor.setText(h.text);
  page.programVersion = h.program?.program_version ?? 0;
  page.machines = new Map((h.program?.machines ?? []).map((m) => [m.path, m]));
  page.structureDirty = true;
  if (h.check) showCheck(h.check);
  applyState(h.state);
  page.sim = h.sim !== null;
  controls.enableSim(page.sim);
  $("lrp-sim-pane").hidden = !page.sim;
  sim.setWorld(h.sim?.world ?? null, h.sim?.frame ?? null);
  notifier.add(h.notifications, false);
  editor.clearNotices(); // a reconnection: the recent notices below are what the run has now
  noticeMarks.clear();
  editor.addNotices(h.notifications);
  if (h.last_update) showUpdate(h.last_update, false);
  if (h.save) receive(h.save);
  schedule();
}

conn.connect();
