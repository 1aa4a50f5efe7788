// Which WebGL renderer names are software rasterizers (web/render/software-gl.ts).
import { describe, expect, test } from 'vitest';
import { isSoftwareRenderer, softwareWebGL } from '../../../web/render/software-gl.ts';

describe('software WebGL', () => {
  test('SwiftShader, llvmpipe and WARP are software; real GPUs are not', () => {
    for (const name of [
      'ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero) (0x0000C0DE)), SwiftShader driver)',
      'Google SwiftShader',
      'llvmpipe (LLVM 15.0.6, 256 bits)',
      'ANGLE (Microsoft, Microsoft Basic Render Driver Direct3D11 vs_5_0 ps_5_0, D3D11)',
      'Mesa OffScreen softpipe',
    ]) expect(isSoftwareRenderer(name), name).toBe(true);
    for (const name of [
      'ANGLE (NVIDIA, NVIDIA GeForce RTX 3060 (0x00002503) Direct3D11 vs_5_0 ps_5_0, D3D11)',
      'Apple M2',
      'ANGLE (Intel, Mesa Intel(R) UHD Graphics 620 (KBL GT2), OpenGL 4.6)',
      'Mali-G78',
      'Adreno (TM) 740',
    ]) expect(isSoftwareRenderer(name), name).toBe(false);
  });

  test('without a DOM (Node, a worker) the probe says false', () => {
    expect(softwareWebGL()).toBe(false);
  });
});
