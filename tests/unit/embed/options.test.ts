import { describe, expect, it } from 'vitest';
import { MAX_WIDGET_SEED, parseWidgetOptions, readFlag, WidgetOptionError, type WidgetAttribute } from '../../../web/embed/options.ts';

const PAGE = 'https://example.org/blog/post.html';
const MODELS = 'https://cdn.example.net/dance/models/';

function parse(attributes: Partial<Record<WidgetAttribute, string>>) {
  return parseWidgetOptions((name) => attributes[name] ?? null, PAGE, MODELS);
}

describe('widget options', () => {
  it('resolves src, character and models against the page; defaults are seed 0, default dancer, no autoplay, controls or listen', () => {
    expect(parse({ src: 'song.mp3' })).toEqual({
      src: 'https://example.org/blog/song.mp3',
      character: { kind: 'default' },
      seed: 0,
      edits: null,
      autoplay: false,
      controls: false,
      listen: false,
      modelsUrl: MODELS,
    });
    expect(parse({ models: '/m' }).modelsUrl).toBe('https://example.org/m/');
    expect(parse({ character: 'stick' }).character).toEqual({ kind: 'stick' });
    expect(parse({ character: 'rigs/My%20Dancer.VRM' }).character).toEqual({
      kind: 'url',
      url: 'https://example.org/blog/rigs/My%20Dancer.VRM',
      fileName: 'My Dancer.VRM',
    });
    expect(parse({}).src).toBeNull();
  });

  it('reads boolean attributes as HTML does, plus the query-string forms 0/false', () => {
    expect(readFlag('')).toBe(true);
    expect(readFlag('autoplay')).toBe(true);
    expect(readFlag('1')).toBe(true);
    expect(readFlag(null)).toBe(false);
    expect(readFlag('0')).toBe(false);
    expect(readFlag('False')).toBe(false);
    expect(parse({ controls: '', autoplay: 'false' })).toMatchObject({ controls: true, autoplay: false });
    expect(parse({ listen: '' })).toMatchObject({ listen: true });
    expect(parse({ listen: '0' })).toMatchObject({ listen: false });
  });

  it('accepts seeds 0..2^31-1 and names the attribute and the valid range otherwise', () => {
    expect(parse({ seed: ' 42 ' }).seed).toBe(42);
    expect(parse({ seed: String(MAX_WIDGET_SEED) }).seed).toBe(MAX_WIDGET_SEED);
    for (const bad of ['-1', '1.5', 'abc', String(MAX_WIDGET_SEED + 1)]) {
      expect(() => parse({ seed: bad })).toThrow(new RegExp(`seed attribute must be a whole number from 0 to ${MAX_WIDGET_SEED}, got "${bad.replace('.', '\\.')}"`));
    }
  });

  it('refuses characters that are neither a keyword nor a rig file, and URLs that are not http(s)', () => {
    expect(() => parse({ character: 'robot.fbx' })).toThrow(/default or stick, or the URL of a \.glb, \.gltf, \.vrm file; got "robot\.fbx"/);
    expect(() => parse({ src: 'javascript:alert(1)' })).toThrow(WidgetOptionError);
    expect(() => parse({ src: 'javascript:alert(1)' })).toThrow(/only http:, https:/);
    expect(() => parse({ models: 'data:text/plain,x' })).toThrow(/The models attribute/);
  });
});
