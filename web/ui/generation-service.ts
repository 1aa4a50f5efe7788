// The page's generation service over web/generation's worker client: the models load
// and the backend opens at page load (prepare), so a song later needs no request.
import { DanceGenerator, type LiveDance } from '../generation/client.ts';
import type { ModelFileUrls } from '../generation/model-store.ts';
import type { BackendInfo, DanceEditing, DanceGenerationService, DanceStartOptions, GenerationProgress, SongAnalysis } from './services.ts';
import type { DanceMotion, SkeletonDefinition } from '../motion/types.ts';

export class WorkerGenerationService implements DanceGenerationService {
  private generator: Promise<DanceGenerator> | null = null;

  constructor(
    private readonly modelsUrl: string,
    /** Per-file URLs of a bundled model set; modelsUrl then only names it. */
    private readonly modelFiles?: ModelFileUrls,
  ) {}

  async prepare(): Promise<BackendInfo> {
    this.generator ??= DanceGenerator.create({ modelsUrl: this.modelsUrl, modelFiles: this.modelFiles });
    const generator = await this.generator;
    const webgpu = generator.backend.fallbacks.find((f) => f.backend === 'webgpu');
    return generator.backend.backend === 'webgpu'
      ? { backend: 'webgpu' }
      : { backend: 'wasm', fallbackReason: webgpu ? webgpu.reason : 'not requested' };
  }

  startHelpers(options: { load?: boolean } = {}): void {
    void this.generator?.then((g) => g.startHelpers(options), () => undefined);
  }

  async skeleton(): Promise<SkeletonDefinition> {
    await this.prepare();
    return (await this.generator!).skeleton;
  }

  async start(
    analysis: SongAnalysis,
    seed: number,
    signal: AbortSignal,
    onProgress: (progress: GenerationProgress) => void,
    options: DanceStartOptions = {},
  ): Promise<{ motion: DanceMotion; finished: Promise<void>; editing: DanceEditing }> {
    await this.prepare();
    const generator = await this.generator!;
    signal.throwIfAborted();
    const job = generator.generate(analysis.features, {
      seed,
      onWindow: (window) => onProgress({ windowsDone: window.index + 1, windowCount: window.windowCount, startFrame: window.startFrame }),
      edits: options.edits,
      editable: options.editable,
    });
    // The abort stops the job, or later frees the finished dance the worker keeps for edits.
    signal.addEventListener('abort', () => job.cancel(), { once: true });
    const finished = job.done.then(() => undefined);
    // `finished` may reject before anyone awaits it (a cancel during the first window).
    finished.catch(() => undefined);
    const opened = await job.opened;
    await job.firstWindow;
    const editing: DanceEditing = {
      editableBeatFrames: opened.editableBeatFrames,
      edits: opened.edits,
      editsError: opened.editsError,
      edit: (list) => job.edit(list),
      alternatives: (beatFrame, drawSeeds) => job.alternatives(beatFrame, drawSeeds),
    };
    return { motion: job.motion, finished, editing };
  }

  /** A live-mode dance in the generation worker, with its skeleton and window shape. */
  async openLive(seed: number): Promise<{ dance: LiveDance; skeleton: SkeletonDefinition; fps: number; windowFrames: number; seedFrames: number }> {
    await this.prepare();
    const generator = await this.generator!;
    const { fps, windowFrames, seedFrames } = generator.info;
    return { dance: generator.openLive({ seed }), skeleton: generator.skeleton, fps, windowFrames, seedFrames };
  }

  dispose(): void {
    void this.generator?.then((g) => g.dispose(), () => undefined);
    this.generator = null;
  }
}
