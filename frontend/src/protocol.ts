/** The messages of docs/protocol.md (version 1), as the page sees them. */

export const PROTOCOL_VERSION = 1;

export interface Diagnostic {
  line: number;
  column: number;
  end_line: number | null;
  end_column: number | null;
  severity: "error" | "warning";
  message: string;
  code: string | null;
}

export interface CheckMsg {
  type: "check";
  text_version: number;
  in_reply_to: number | null;
  ok: boolean;
  applied: boolean;
  diagnostics: Diagnostic[];
}

export interface StateDef {
  name: string;
  line: number;
  machines: string[];
  spawns?: string[];
}

export interface TransitionDef {
  id: number;
  kind: "on" | "wildcard" | "eps" | "ontime";
  name: string | null;
  label: string;
  source: string | null;
  target: string;
  inline?: boolean;
  trigger: string | number | null;
  ontime?: string | number | null;
  line: number;
}

export interface MachineDef {
  path: string;
  name: string;
  line: number;
  parent?: string | null;
  states: StateDef[];
  variables: string[];
  events: string[];
  transitions: TransitionDef[];
}

export interface ProgramMsg {
  type: "program";
  program_version: number;
  filename: string;
  machines: MachineDef[];
}

/** One splice of a list: `remove` items from `at`, `insert` put there. */
export interface Splice<T> {
  at: number;
  remove: number;
  insert: T[];
}

/** A machine of a `program_delta`: unchanged (its path), whole, or its states and
 * transitions as splices of the lists of the page's machine of that path. */
export type MachineDelta = string | MachineDef | (Omit<MachineDef, "states" | "transitions"> & {
  states: Splice<StateDef>;
  transitions: Splice<TransitionDef>;
});

/** The `program` of `program_version` as the difference from the one of `base_version`
 * (the one this page has): sent instead of `program` once the page asked for deltas. */
export interface ProgramDeltaMsg {
  type: "program_delta";
  program_version: number;
  base_version: number;
  machines: MachineDelta[];
}

function spliced<T>(list: T[], s: Splice<T>): T[] {
  if (s.remove === 0 && s.insert.length === 0) return list;
  return [...list.slice(0, s.at), ...s.insert, ...list.slice(s.at + s.remove)];
}

/** The machines of a `program_delta` applied to `base` (the machines of its base version,
 * by path): an unchanged machine is the very object of `base`, and so are the states and
 * transitions a splice keeps. Null when the delta names a machine `base` lacks. */
export function applyProgramDelta(base: Map<string, MachineDef>, machines: MachineDelta[]): MachineDef[] | null {
  const out: MachineDef[] = [];
  for (const m of machines) {
    if (typeof m === "string") {
      const kept = base.get(m);
      if (!kept) return null;
      out.push(kept);
    } else if (Array.isArray(m.states) && Array.isArray(m.transitions)) {
      out.push(m as MachineDef);
    } else {
      const old = base.get(m.path);
      if (!old || Array.isArray(m.states) || Array.isArray(m.transitions)) return null;
      out.push({ ...m, states: spliced(old.states, m.states), transitions: spliced(old.transitions, m.transitions) });
    }
  }
  return out;
}

export interface Timer {
  id: number;
  label: string;
  total_ms: number | null;
  elapsed_ms: number;
}

export interface InstanceView {
  path: string;
  machine: string;
  state: string;
  parent: string | null;
  entered_ms: number;
  last_transition: string | null;
  last_transition_ms: number | null;
  timers: Timer[];
}

export interface Fired {
  instance: string;
  label: string;
  from: string | null;
  to: string;
  time_ms: number;
}

export interface Stuck {
  where: string;
  line: number | null;
  column: number | null;
  for_ms: number;
}

/** A breakpoint of the run: `where` is its text (`follower/looking`, `t-bumpturn`,
 * `looking->moving`, `notification:exception`). */
export interface BreakpointDef {
  where: string;
  kind: "state" | "transition" | "notification";
  target: string;
}

/** A breakpoint hit (a `breakpoint` record of the run). */
export interface BreakpointHit {
  breakpoint: string;
  kind: "state" | "transition" | "notification";
  instance: string;
  state: string | null;
  transition: string | null;
  message: string | null;
  step: number;
  time_ms: number;
}

export interface BreakpointsMsg {
  type: "breakpoints";
  breakpoints: BreakpointDef[];
  in_reply_to: number | null;
}

export interface StateMsg {
  type: "state";
  full: boolean;
  step: number;
  time_ms: number;
  status: "running" | "paused" | "stopped";
  steps_per_s: number;
  delay_ms: number;
  speed: number | string | null;
  program_version: number;
  text_version: number;
  instances?: InstanceView[];
  variables?: Record<string, Record<string, unknown>>;
  fired?: Fired[];
  stuck: Stuck | null;
  /** The hits the run is paused at (null when it is not paused at a breakpoint). */
  paused_at?: BreakpointHit[] | null;
}

export interface Notification {
  kind: string;
  severity: "error" | "warning" | "info";
  message: string;
  instance?: string | null;
  file?: string | null;
  line?: number | null;
  column?: number | null;
  time_ms?: number | null;
}

export interface UpdateMsg {
  type: "update";
  program_version: number;
  text_version: number;
  applied: boolean;
  restarted: boolean;
  reason: string | null;
  added: string[];
  removed: string[];
  changed: string[];
  summary: string;
}

export interface SavedMsg {
  type: "saved";
  text_version: number;
  ok: boolean;
  path: string;
  error: string | null;
  conflict_file: string | null;
}

export interface World {
  name?: string;
  size: [number, number];
  lines: { points: [number, number][]; width: number; closed?: boolean }[];
  boxes: { center: [number, number]; size: [number, number]; angle?: number }[];
  walls?: { points: [number, number][]; thickness: number }[];
  border?: boolean;
  white?: number;
  dark?: number;
  robot?: { body_radius?: number; light_offset?: number; light_radius?: number; range_max?: number };
}

export interface SimFrame {
  type?: "sim";
  time_ms: number;
  pose: { x: number; y: number; theta: number };
  trail: [number, number][];
  sensors: { light?: number; bumper?: boolean; range_mm?: number };
  moving?: boolean;
  speed?: number | string;
}

export interface HelloMsg {
  type: "hello";
  protocol: number;
  client_id: string;
  file: string;
  text: string;
  text_version: number;
  check: CheckMsg | null;
  program: ProgramMsg | null;
  state: StateMsg;
  sim: { world: World; frame: SimFrame | null } | null;
  notifications: Notification[];
  last_update: UpdateMsg | null;
  save: SavedMsg | null;
  breakpoints?: BreakpointDef[];
  /** The server sends `program_delta` to a page that asks for it (`program_deltas`). */
  program_deltas?: boolean;
}

export interface TextMsg {
  type: "text";
  text: string;
  text_version: number;
  origin: "page" | "disk";
  client_id: string | null;
}

export interface ErrorMsg {
  type: "error";
  code: string;
  message: string;
  in_reply_to: number | null;
}

/** The answer to a `set_variable` that was applied. */
export interface VariableSetMsg {
  type: "variable_set";
  in_reply_to: number;
  scope: string;
  name: string;
  value: unknown;
}

export type ServerMsg =
  | HelloMsg
  | TextMsg
  | CheckMsg
  | ProgramMsg
  | ProgramDeltaMsg
  | StateMsg
  | ({ type: "notifications"; items: Notification[]; dropped?: number })
  | UpdateMsg
  | (SimFrame & { type: "sim" })
  | SavedMsg
  | ErrorMsg
  | BreakpointsMsg
  | (BreakpointHit & { type: "breakpoint_hit" })
  | VariableSetMsg
  | { type: "pong"; in_reply_to: number };
