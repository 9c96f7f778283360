/** Breakpoints in the page: the run's list (one set shared by every page, sent by the server),
 * which states and edges of a diagram it marks, what a click on one toggles, and the words of
 * the status line for a hit (docs/protocol.md, "Breakpoints"). */
import type { BreakpointDef, BreakpointHit, MachineDef, TransitionDef } from "./protocol";

/** The breakpoint text of a transition: its name, or `source->target` when unnamed. */
export function edgeWhere(t: TransitionDef): string {
  return t.name ?? `${t.source ?? "*"}->${t.target}`;
}

function arrow(t: TransitionDef): string {
  return `${t.source ?? "*"}->${t.target}`;
}

export class PageBreakpoints {
  private wheres = new Set<string>();
  list: BreakpointDef[] = [];

  set(list: BreakpointDef[]): void {
    this.list = list;
    this.wheres = new Set(list.map((b) => b.where));
  }

  /** The breakpoint set on `state` of instance `instance` (machine `def`): the instance path
   * form first, then the `machine/state` form that every instance of the machine shares. */
  onState(instance: string, def: MachineDef, state: string): string | null {
    const full = `${instance}/${state}`;
    if (this.wheres.has(full)) return full;
    const short = `${def.name}/${state}`;
    return this.wheres.has(short) ? short : null;
  }

  onEdge(t: TransitionDef): string | null {
    if (t.name !== null && this.wheres.has(t.name)) return t.name;
    return this.wheres.has(arrow(t)) ? arrow(t) : null;
  }

  /** What a click on a state does: remove the breakpoint that marks it, or set one on this
   * instance's state. */
  toggleState(instance: string, def: MachineDef, state: string): { add: boolean; where: string } {
    const set = this.onState(instance, def, state);
    return set ? { add: false, where: set } : { add: true, where: `${instance}/${state}` };
  }

  toggleEdge(t: TransitionDef): { add: boolean; where: string } {
    const set = this.onEdge(t);
    return set ? { add: false, where: set } : { add: true, where: edgeWhere(t) };
  }
}

/** Does `hit` name edge `t` of instance `instance`? */
export function hitsEdge(hit: BreakpointHit, instance: string, t: TransitionDef): boolean {
  if (hit.kind !== "transition" || hit.instance !== instance || hit.transition === null) return false;
  if (hit.transition === t.name || hit.transition === arrow(t)) return true;
  return t.kind === "wildcard" && t.name === null && hit.transition.endsWith(`->${t.target}`);
}

/** The status line's head for a pause at `hits` (one step's hits): what was hit, and in
 * which instance, e.g. `paused at breakpoint t-moving in follower`. */
export function hitText(hits: BreakpointHit[]): string {
  const names = hits.map((h) => h.breakpoint).join(", ");
  // the instance, unless every breakpoint's own text starts with it (an instance path)
  const where = [...new Set(hits.filter((h) => h.instance && !h.breakpoint.startsWith(`${h.instance}/`))
    .map((h) => h.instance))].join(", ");
  return `paused at breakpoint ${names}${where ? ` in ${where}` : ""}`;
}

/** The footer's line for the same pause: what each hit was, in the run's words. */
export function hitDetail(hits: BreakpointHit[]): string {
  const what = hits.map((h) => h.message ?? h.breakpoint).join("; ");
  return `breakpoint: ${what} (step ${hits[0]?.step ?? 0}); Resume or Step to go on`;
}
