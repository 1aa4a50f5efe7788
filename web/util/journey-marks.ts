// The moments of a person's journey (page load → engine ready → song → dance) as
// performance marks, from the page and from both workers. bench/journey.bench.ts reads
// them (each thread's marks against its own time origin); a developer sees them in the
// browser's performance panel. A mark costs microseconds and sends nothing anywhere.

export const JOURNEY_MARK_PREFIX = 'daw:';

/** Page marks: `app:*` start-up, `engine:*` the runtime, `song:*` one song's way to a dance. */
export type PageMark =
  | 'app:start'
  | 'app:workers-created'
  | 'app:stage-created'
  | 'app:first-frame'
  | 'engine:ready'
  | 'song:given'
  | 'song:decoded'
  | 'song:analysed'
  | 'song:first-window'
  | 'song:playable'
  | 'song:play-shown'
  | 'song:first-dance-frame'
  | 'song:complete';

/** Generation-worker marks (the runtime's start-up: `gen:model:<file>` one network verified,
 * `gen:session:<file>` its session created; and each job). */
export type GenerationMark =
  | 'gen:worker-start'
  | `gen:model:${string}`
  | 'gen:models-loaded'
  | 'gen:probe-done'
  | 'gen:runtime-loaded'
  | `gen:session:${string}`
  | `gen:warmup:${string}`
  | 'gen:opened'
  | 'gen:job-start'
  | 'gen:first-window'
  | 'gen:job-done';

/** Analysis-worker marks. */
export type AnalysisMark = 'audio:worker-start' | 'audio:job-start' | 'audio:job-done' | 'audio:features-start' | 'audio:features-done';

export type JourneyMark = PageMark | GenerationMark | AnalysisMark;

export function markJourney(name: JourneyMark): void {
  // Node (the CLI, the benches) has performance.mark too; a missing one is no error.
  globalThis.performance?.mark?.(`${JOURNEY_MARK_PREFIX}${name}`);
}
