/** What a keystroke shows besides its diagram (the `update`'s status line and toast, the
 * `check`'s diagnostics), held back while the `program` of that keystroke is on its way and
 * done in a task after the frame that painted its diagram: drawn first, that diagram is
 * on screen a few ms sooner (bench/page_bench.py), and the rest follows within a frame.
 * The server says when no program is coming (a `check` that was not applied, an `update`
 * that changed no structure, a `stale` edit): the held work is done then. Nothing is held
 * longer than AFTER_DRAW_MS, which only an answer that never comes (a lost connection, an
 * edit that changed nothing) waits for. */

/** The longest (ms) the live views wait for a keystroke's diagram (main.ts): within the
 * 100 ms an edit may take, so the robot's views never stall for longer. */
export const HOLD_MS = 80;

/** The longest (ms) held work waits for the diagram. Longer than HOLD_MS: this work is
 * the keystroke's own (its status line, toast and warnings) and shows nothing live, and
 * on a loaded machine a diagram may take longer than HOLD_MS to come; done before it, the
 * work would only delay it. */
export const AFTER_DRAW_MS = 250;

export class AfterDraw {
  /** Held work by key: a newer `check` replaces the older one still held. */
  private jobs = new Map<string, () => void>();
  private expecting = false;
  /** The diagram was drawn and its frame is not painted yet: work that comes meanwhile
   * (the `check`, sent after the `program`) waits for that paint too. */
  private painting = false;
  private timer: number | null = null;

  /** A program may be coming (the page sent an edit): hold work until it is drawn. */
  expect(): void {
    this.expecting = true;
    if (this.timer === null) this.timer = window.setTimeout(() => this.flush(), AFTER_DRAW_MS);
  }

  /** Do `job` now, or after the coming diagram when one is expected. */
  run(key: string, job: () => void): void {
    if (!this.expecting && !this.painting) return job();
    this.jobs.delete(key); // keep the order of arrival
    this.jobs.set(key, job);
  }

  /** The diagram of the new program was drawn: the held work, and what comes before the
   * frame is painted, runs once it was painted (`painted` queues a job for then). */
  drawn(painted: (job: () => void) => void): void {
    if (!this.expecting) return;
    this.stopTimer();
    this.expecting = false;
    this.painting = true;
    painted(() => {
      if (!this.painting) return; // flushed meanwhile
      this.painting = false;
      for (const job of this.take()) job();
    });
  }

  /** No program is coming after all: do the held work now. */
  flush(): void {
    this.stopTimer();
    this.expecting = this.painting = false;
    for (const job of this.take()) job();
  }

  private stopTimer(): void {
    if (this.timer !== null) window.clearTimeout(this.timer);
    this.timer = null;
  }

  /** The held jobs, the `check` first: its diagnostics make CodeMirror set the page's
   * selection, which lays the page out at once; before the update's status line, toast and
   * log entry, that layout has nothing left to do (the diagram's frame did it), and the
   * frame after lays those out once. */
  private take(): (() => void)[] {
    const jobs = [...this.jobs].sort(([a], [b]) => Number(b === "check") - Number(a === "check")).map(([, job]) => job);
    this.jobs.clear();
    return jobs;
  }
}
