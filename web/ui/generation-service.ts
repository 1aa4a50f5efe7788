// The page's generation service over web/generation's worker client: the models load
// and the backend opens at page load (prepare), so a song later needs no request.
import { DanceGenerator } from '../generation/client.ts';
import type { ModelFileUrls } from '../generation/model-store.ts';
import type { BackendInfo, DanceGenerationService, GenerationProgress, SongAnalysis } from './services.ts';
import type { DanceMotion } from '../motion/types.ts';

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

  async start(
    analysis: SongAnalysis,
    seed: number,
    signal: AbortSignal,
    onProgress: (progress: GenerationProgress) => void,
  ): Promise<{ motion: DanceMotion; finished: Promise<void> }> {
    await this.prepare();
    const generator = await this.generator!;
    signal.throwIfAborted();
    const job = generator.generate(analysis.features, {
      seed,
      onWindow: (window) => onProgress({ windowsDone: window.index + 1, windowCount: window.windowCount }),
    });
    const onAbort = (): void => job.cancel();
    signal.addEventListener('abort', onAbort, { once: true });
    const finished = job.done.then(
      () => { signal.removeEventListener('abort', onAbort); },
      (error: unknown) => { signal.removeEventListener('abort', onAbort); throw error; },
    );
    // `finished` may reject before anyone awaits it (a cancel during the first window).
    finished.catch(() => undefined);
    await job.firstWindow;
    return { motion: job.motion, finished };
  }

  dispose(): void {
    void this.generator?.then((g) => g.dispose(), () => undefined);
    this.generator = null;
  }
}
