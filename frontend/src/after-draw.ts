/** What a keystroke shows besides its diagram (the `update`'s status line and toast, the
 * `check`'s diagnostics), held back while the `program` of that keystroke is on its way and
 * done in a task after the frame that painted its diagram: drawn first, that diagram is
 * on screen a few ms sooner (bench/page_bench.py), and the rest follows within a frame.
 * Nothing is held longer than HOLD_MS, so a program that never comes (an edit that changed
 * no structure) delays nothing for long. */

/** The longest (ms) held work waits for the diagram; within the 100 ms an edit may take. */
export const HOLD_MS = 80;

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
    if (this.timer === null) this.timer = window.setTimeout(() => this.flush(), HOLD_MS);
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

  private take(): (() => void)[] {
    const jobs = [...this.jobs.values()];
    this.jobs.clear();
    return jobs;
  }
}
