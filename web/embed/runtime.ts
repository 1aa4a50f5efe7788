// The model runtime every <dance-anyway> on a page shares: one generation worker (one
// set of ONNX sessions) per models URL, one analysis worker and one AudioContext for
// all widgets. Widgets lease it; the last lease returned frees it.
import { WorkerSongAnalyzer } from '../ui/audio-service.ts';
import { WorkerGenerationService } from '../ui/generation-service.ts';
import type { ModelFileUrls } from '../generation/model-store.ts';
import type { BackendInfo, DanceGenerationService, SongAnalyzer } from '../ui/services.ts';
import type { LiveModeServices } from '../ui/listen-service.ts';

export interface RuntimeLease {
  readonly analyzer: SongAnalyzer;
  readonly generator: DanceGenerationService;
  /** Models loaded and a backend open (shared: the first widget's call starts it). */
  readonly prepared: Promise<BackendInfo>;
  /** Live mode (the listen attribute) on the same two workers. */
  readonly live: Pick<LiveModeServices, 'openAnalysis' | 'openDance'>;
  /** The page's one AudioContext for widget playback, created on first use. */
  audioContext(): AudioContext;
  /** True once this runtime failed to start and was dropped: lease again to retry. */
  stale(): boolean;
  /** Gives the lease back; idempotent. */
  release(): void;
}

interface GeneratorEntry {
  readonly service: WorkerGenerationService;
  prepared: Promise<BackendInfo> | null;
  leases: number;
}

const generators = new Map<string, GeneratorEntry>();
let analyzer: WorkerSongAnalyzer | null = null;
let analyzerLeases = 0;
let context: AudioContext | null = null;

/**
 * Freeing waits a task: a widget moved in the DOM is disconnected and connected again
 * in one task, and must not reload the models.
 */
function later(task: () => void): void {
  setTimeout(task, 0);
}

/**
 * Leases the runtime for models served from `modelsUrl` (absolute URL of a folder), or,
 * with `modelFiles`, from those per-file URLs (modelsUrl then only names the set).
 */
export function leaseRuntime(modelsUrl: string, modelFiles?: ModelFileUrls): RuntimeLease {
  let entry = generators.get(modelsUrl);
  if (!entry) {
    entry = { service: new WorkerGenerationService(modelsUrl, modelFiles), prepared: null, leases: 0 };
    generators.set(modelsUrl, entry);
  }
  const current = entry;
  current.leases++;
  if (current.prepared === null) {
    current.prepared = current.service.prepare();
    // A failed start is not kept: the next widget (or a retry) starts again.
    current.prepared.catch(() => {
      if (generators.get(modelsUrl) === current) {
        generators.delete(modelsUrl);
        current.service.dispose();
      }
    });
  }
  analyzer ??= new WorkerSongAnalyzer();
  analyzerLeases++;
  const leasedAnalyzer = analyzer;
  let released = false;
  return {
    analyzer: leasedAnalyzer,
    generator: current.service,
    prepared: current.prepared,
    live: {
      openAnalysis: (sampleRateHz, onBatch, onError, samples) => leasedAnalyzer.openLive(sampleRateHz, onBatch, onError, samples),
      openDance: (seed) => current.service.openLive(seed),
    },
    audioContext: () => {
      context ??= new AudioContext({ latencyHint: 'playback' });
      return context;
    },
    stale: () => generators.get(modelsUrl) !== current,
    release: () => {
      if (released) return;
      released = true;
      current.leases--;
      analyzerLeases--;
      later(() => {
        if (current.leases === 0 && generators.get(modelsUrl) === current) {
          generators.delete(modelsUrl);
          current.service.dispose();
        }
        if (analyzerLeases === 0 && analyzer === leasedAnalyzer) {
          analyzer.dispose();
          analyzer = null;
          void context?.close();
          context = null;
        }
      });
    },
  };
}

/** How many model runtimes are open now (tests check that widgets share one). */
export function openRuntimeCount(): number {
  return generators.size;
}
