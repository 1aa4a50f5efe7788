// Screenshots of the app page for a visual check (not a test):
//   npx tsx tests/browser/app-screens.ts <out-dir> [--song]
// With --song, the demo song is loaded from a file first, so the views show a dance.
import { mkdir } from 'node:fs/promises';
import path from 'node:path';
import { openPage, repoRoot, startAppServer } from '../helpers/browser.ts';
import { waitForDance, waitForEngine } from './app-helpers.ts';

async function main(): Promise<void> {
  const outDir = path.resolve(process.argv[2] ?? 'screens');
  const withSong = process.argv.includes('--song');
  await mkdir(outDir, { recursive: true });
  const { server, url } = await startAppServer();
  const session = await openPage(url);
  try {
    const { page } = session;
    await waitForEngine(page).catch((error: unknown) => console.warn(String(error)));
    const widths: Array<[string, number, number]> = [['desktop', 1280, 800], ['phone', 375, 760]];
    for (const [name, width, height] of widths) {
      await page.setViewportSize({ width, height });
      await page.screenshot({ path: path.join(outDir, `${name}-start.png`), fullPage: true });
    }
    if (withSong) {
      await page.setViewportSize({ width: 1280, height: 800 });
      await page.setInputFiles('#song-input', path.join(repoRoot, 'public/songs/groove-120.mp3'));
      await page.waitForSelector('#progress-card:not([hidden])');
      await page.screenshot({ path: path.join(outDir, 'desktop-progress.png') });
      await waitForDance(page);
      await page.keyboard.press('ArrowRight');
      await page.keyboard.press('ArrowRight');
      for (const [name, width, height] of widths) {
        await page.setViewportSize({ width, height });
        await page.waitForTimeout(300); // layout settles after the resize (a visual aid, not a test)
        await page.screenshot({ path: path.join(outDir, `${name}-dance.png`), fullPage: true });
      }
    }
    if (withSong) {
      await page.setViewportSize({ width: 375, height: 760 });
      await page.click('#help-button');
      await page.waitForSelector('#help-dialog[open]');
      await page.screenshot({ path: path.join(outDir, 'phone-help.png') });
      await page.keyboard.press('Escape');
    }
    console.log(`screenshots in ${outDir}; page problems: ${JSON.stringify(session.problems.list)}`);
  } finally {
    await session.close();
    await server.close();
  }
}

await main();
