import { describe, expect, it } from 'vitest';
import { precachedPath, precacheName, runtimeCacheName, staleCaches } from '../../../web/offline/cache-plan.ts';
import { precachePublicFile } from '../../../web/offline/precache-plugin.ts';

const SCOPE = 'https://dance.example/app/';
const FILES = new Set(['index.html', 'embed.html', 'assets/main-abc.js', 'models/bps.onnx']);

describe('offline cache plan', () => {
  it('activate drops our caches of other versions and keeps the current ones and caches we do not own', () => {
    const names = [precacheName('old1'), runtimeCacheName('old1'), precacheName('new2'), runtimeCacheName('new2'), 'danceanyway-models-v1', 'someone-else'];
    expect(staleCaches(names, 'new2')).toEqual([precacheName('old1'), runtimeCacheName('old1')]);
    expect(staleCaches(names, 'old1')).toEqual([precacheName('new2'), runtimeCacheName('new2')]);
  });

  it('maps requests inside the scope to precached paths; pages ignore their query, files do not', () => {
    expect(precachedPath('https://dance.example/app/', SCOPE, FILES, true)).toBe('index.html');
    expect(precachedPath('https://dance.example/app/?song=demo&seed=3', SCOPE, FILES, true)).toBe('index.html');
    expect(precachedPath('https://dance.example/app/embed.html?src=x.mp3', SCOPE, FILES, true)).toBe('embed.html');
    expect(precachedPath('https://dance.example/app/models/bps.onnx', SCOPE, FILES, false)).toBe('models/bps.onnx');
    expect(precachedPath('https://dance.example/app/models/bps.onnx?v=2', SCOPE, FILES, false)).toBeNull();
    expect(precachedPath('https://dance.example/other/index.html', SCOPE, FILES, true)).toBeNull();
    expect(precachedPath('https://cdn.example/app/index.html', SCOPE, FILES, true)).toBeNull();
    expect(precachedPath('https://dance.example/app/songs/waltz.mp3', SCOPE, FILES, false)).toBeNull();
  });

  it('precaches every public file but the parity fixture and the songs other than the demo', () => {
    const demo = { audioFile: 'groove-120.mp3', beatsFile: 'groove-120.beats.json' };
    const kept = ['models/spec.json', 'models/bps.onnx', 'models/fixture.json', 'songs/songs.json', 'songs/groove-120.mp3', 'songs/groove-120.beats.json', 'songs/waltz-90.mp3', 'icons/icon-192.png', 'manifest.webmanifest']
      .filter((f) => precachePublicFile(f, demo));
    expect(kept).toEqual(['models/spec.json', 'models/bps.onnx', 'songs/songs.json', 'songs/groove-120.mp3', 'songs/groove-120.beats.json', 'icons/icon-192.png', 'manifest.webmanifest']);
  });
});
