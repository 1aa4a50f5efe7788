// Whether WebGL here is drawn by a software rasterizer (SwiftShader, llvmpipe, WARP: a
// machine without GPU acceleration, or a headless browser). There every pixel is shaded
// on the CPU, on the cores the networks and the audio analysis need too, and the stage
// draws without multisampling and with a smaller shadow map (stage.ts): 2–3× cheaper
// frames (`npm run bench -- --filter render`).

/** Renderer names of software rasterizers, as WebGL reports them. */
export const SOFTWARE_RENDERER = /swiftshader|llvmpipe|softpipe|software rasterizer|microsoft basic render|\bwarp\b/i;

export function isSoftwareRenderer(name: string): boolean {
  return SOFTWARE_RENDERER.test(name);
}

let probed: boolean | null = null;

/**
 * True when a WebGL2 context of this page would be software-rendered. Probed once with a
 * 1 × 1 canvas whose context is then released; false where there is no DOM or no WebGL2.
 */
export function softwareWebGL(): boolean {
  if (probed !== null) return probed;
  probed = false;
  if (typeof document === 'undefined') return probed;
  try {
    const canvas = document.createElement('canvas');
    canvas.width = 1;
    canvas.height = 1;
    const gl = canvas.getContext('webgl2');
    if (gl) {
      const info = gl.getExtension('WEBGL_debug_renderer_info');
      probed = isSoftwareRenderer(String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER)));
      gl.getExtension('WEBGL_lose_context')?.loseContext();
    }
  } catch {
    probed = false;
  }
  return probed;
}
