/** What a keystroke shows besides its diagram (the `check`'s diagnostics, the `update`'s
 * status line and toast), held back while the `program` of that keystroke is on its way and
 * done in the task after the frame that painted its diagram: drawn first, that diagram is
 * on screen a few ms sooner (bench/page_bench.py), and the rest follows within a frame.
 * Nothing is held longer than HOLD_MS, so a program that never comes (an edit that changed
 * no structure) delays nothing for long. */

/** The longest (ms) held work waits for the diagram; within the 100 ms an edit may take. */
export const HOLD_MS = 80;

export class AfterDraw {
  /** Held work by key: a newer `check` replaces the older one still held. */
  private jobs = new Map<string, () => void>();
  private expecting = false;
  private timer: number | null = null;

  /** A program is coming (the page's edit was applied): hold work until it is drawn. */
  expect(): void {
    this.expecting = true;
    if (this.timer === null) this.timer = window.setTimeout(() => this.flush(), HOLD_MS);
  }

  /** Do `job` now, or after the coming diagram when one is expected. */
  run(key: string, job: () => void): void {
    if (!this.expecting) return job();
    this.jobs.delete(key); // keep the order of arrival
    this.jobs.set(key, job);
  }

  /** The diagram of the new program was drawn in this frame: the held work runs in a task
   * after it was painted. */
  drawn(): void {
    if (!this.expecting) return;
    const jobs = this.take();
    setTimeout(() => { for (const job of jobs) job(); }, 0);
  }

  /** No program is coming after all: do the held work now. */
  flush(): void {
    for (const job of this.take()) job();
  }

  private take(): (() => void)[] {
    this.expecting = false;
    if (this.timer !== null) window.clearTimeout(this.timer);
    this.timer = null;
    const jobs = [...this.jobs.values()];
    this.jobs.clear();
    return jobs;
  }
}
