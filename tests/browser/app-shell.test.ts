import { afterAll, beforeAll, expect, test } from 'vitest';
import type { ViteDevServer } from 'vite';
import { openPage, startAppServer } from '../helpers/browser.ts';

let server: ViteDevServer;
let url: string;

beforeAll(async () => {
  ({ server, url } = await startAppServer());
});
afterAll(async () => {
  await server?.close();
});

test('the served page shows the app and reports no errors', async () => {
  const session = await openPage(url);
  try {
    await session.page.waitForSelector('#empty-state #demo-song');
    await expect(session.page.title()).resolves.toContain('DanceAnyWay');
    const heading = await session.page.textContent('h1');
    expect(heading).toBe('DanceAnyWay');
    expect(session.problems.list).toEqual([]);
  } finally {
    await session.close();
  }
});
