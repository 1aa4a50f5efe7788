// The widget's live mode (the listen attribute): the app's ListenService on the shared
// runtime's workers, driving the shadow view's Listen button and readout. The widget
// stops drawing its song while it listens; the service draws the live dance.
import { ListenService } from '../ui/listen-service.ts';
import type { DanceStage } from '../ui/services.ts';
import type { RuntimeLease } from './runtime.ts';
import type { ShadowView } from './shadow-view.ts';

export interface WidgetListenHost {
  /** The widget's stage and runtime now (made when the widget joins the page). */
  stage(): DanceStage | null;
  lease(): RuntimeLease | null;
  /** Listening starts: the song pauses. */
  beforeStart(): void;
  /** Listening stopped: the song's dance (if any) comes back. */
  afterStop(): void;
  fail(message: string): void;
}

function onPage<T>(value: T | null): T {
  if (value === null) throw new Error('The widget is no longer on the page.');
  return value;
}

/** The listen attribute: a Listen button (made on first use) and the live dance. */
export class WidgetListen {
  private service: ListenService | null = null;

  constructor(private readonly view: ShadowView, private readonly host: WidgetListenHost) {}

  get active(): boolean {
    return this.service?.active ?? false;
  }

  /** On: the Listen button shows. Off: listening stops and the button goes. */
  apply(on: boolean): void {
    if (on && !this.service) this.service = listenService(this.view, this.host);
    this.view.showListen(on);
    if (!on) void this.stop();
  }

  /** Ends the microphone track and the live dance, if listening. */
  stop(): Promise<void> {
    return this.service?.stop() ?? Promise.resolve();
  }
}

function listenService(view: ShadowView, host: WidgetListenHost): ListenService {
  return new ListenService(
    {
      get stage() {
        return onPage(host.stage());
      },
      openAnalysis: (sampleRateHz, onBatch, onError, samples) => onPage(host.lease()).live.openAnalysis(sampleRateHz, onBatch, onError, samples),
      openDance: async (seed) => onPage(host.lease()).live.openDance(seed),
      beforeStart: () => host.beforeStart(),
      afterStop: () => host.afterStop(),
      showError: (message) => host.fail(message),
      // The readout (role status) already says it: listening, the tempo, stopped.
      announce: () => undefined,
    },
    view.liveControls(),
  );
}
