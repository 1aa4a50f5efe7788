// The generation browser tests' page: web/generation/harness.html (the facade alone on
// window.danceClient), opened through the shared helper, with reload-tolerant evaluation.
import type { Page } from 'playwright-core';
import { openPage, type BrowserSession, type LaunchOptions } from '../helpers/browser.ts';

export type ClientModule = typeof import('../../web/generation/client.ts');

export interface HarnessSession extends BrowserSession {
  /** Problems of the page, less requests cut off by a dev-server reload. */
  problems: BrowserSession['problems'];
  /**
   * Runs `fn` in the page once the facade is loaded, again if a reload cut it off. A
   * string is page code as such (for callers run by tsx, whose helpers the page lacks).
   */
  evaluate<T, A>(fn: ((arg: A) => Promise<T>) | string, arg: A): Promise<T>;
}

async function ready(page: Page): Promise<void> {
  await page.waitForLoadState('load');
  await page.waitForFunction(() => 'danceClient' in window);
}

/**
 * Vite's dependency optimizer may reload a page it has just served, or fail a worker's
 * import while it re-bundles (a dependency first seen in the worker, or a cache that
 * another dev server rewrote). The harness reloads to the same state, so an evaluation
 * cut off that way is simply run again (at most 3 tries: a real failure still shows).
 */
export async function openHarness(appUrl: string, options: LaunchOptions = {}): Promise<HarnessSession> {
  const session = await openPage(`${appUrl}generation/harness.html`, options);
  let reloads = 0;
  const raw = session.problems;
  const problems = {
    get list(): string[] {
      return raw.list.filter((p) => !(reloads > 0 && /^request failed: .*\(net::ERR_ABORTED\)$/.test(p)));
    },
  };
  return {
    ...session,
    problems,
    async evaluate<T, A>(fn: ((arg: A) => Promise<T>) | string, arg: A): Promise<T> {
      for (let attempt = 1; ; attempt++) {
        await ready(session.page);
        try {
          // Playwright's overloads do not take an unconstrained generic argument type.
          const evaluate = session.page.evaluate.bind(session.page) as unknown as (f: ((a: A) => Promise<T>) | string, a: A) => Promise<T>;
          return await evaluate(fn, arg);
        } catch (error) {
          const message = error instanceof Error ? error.message : String(error);
          // A worker module fetched while the optimizer re-bundles gets a 504 and fails to load.
          const cutOff =
            message.includes('Execution context was destroyed') ||
            message.includes("of 'window.danceClient' as it is undefined") ||
            message.includes('generation worker failed to start');
          if (!cutOff || attempt === 3) throw error;
          reloads++;
        }
      }
    },
  };
}
