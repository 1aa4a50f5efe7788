// The 3D stage: renderer, scene, lights, a floor that takes the dancer's shadow.
import {
  ACESFilmicToneMapping, CircleGeometry, Color, DirectionalLight, Fog, GridHelper, HemisphereLight, Mesh,
  MeshStandardMaterial, PCFSoftShadowMap, PerspectiveCamera, Scene, SRGBColorSpace, Vector3, WebGLRenderer,
} from 'three';
import { softwareWebGL } from './software-gl.ts';

export interface StageOptions {
  /**
   * Device pixels per CSS pixel (default: the window's, at most 2; half that where WebGL is
   * software-rendered, SOFTWARE_RENDER_SCALE).
   */
  pixelRatio?: number;
  /** Multisampling (default: on, off where WebGL is software-rendered: software-gl.ts). */
  antialias?: boolean;
  /** Needed to read pixels back after rendering (screenshots, tests). */
  preserveDrawingBuffer?: boolean;
  /** The sun's shadow map, texels a side (default 2048; 1024 where WebGL is software-rendered). */
  shadowMapSize?: number;
}

const BACKGROUND = new Color(0x1d2330);

/**
 * Where WebGL is software-rendered the stage draws at this fraction of the window's pixel
 * ratio (the browser scales the picture up): a frame's cost there grows with its pixels,
 * and a quarter of them makes it about half (`npm run bench -- --filter render`), so the
 * dance keeps more of its frames and holds the page's main thread for less of each.
 */
export const SOFTWARE_RENDER_SCALE = 0.5;

export class Stage {
  readonly renderer: WebGLRenderer;
  readonly scene = new Scene();
  readonly camera = new PerspectiveCamera(40, 1, 0.05, 100);
  private readonly sun: DirectionalLight;
  private readonly floor: Mesh;
  private readonly grid: GridHelper;
  private readonly sunOffset = new Vector3(2.5, 5, 3.5);
  /** What the stage draws with: multisampling, the shadow map's size, device pixels per CSS pixel. */
  readonly quality: { readonly antialias: boolean; readonly shadowMapSize: number; readonly pixelRatio: number };

  constructor(canvas: HTMLCanvasElement, options: StageOptions = {}) {
    const software = (options.antialias === undefined || options.shadowMapSize === undefined || options.pixelRatio === undefined)
      && softwareWebGL();
    this.renderer = new WebGLRenderer({
      canvas, antialias: options.antialias ?? !software, preserveDrawingBuffer: options.preserveDrawingBuffer ?? false,
    });
    const pixelRatio = options.pixelRatio ?? Math.min(globalThis.devicePixelRatio ?? 1, 2) * (software ? SOFTWARE_RENDER_SCALE : 1);
    this.renderer.setPixelRatio(pixelRatio);
    this.renderer.outputColorSpace = SRGBColorSpace;
    this.renderer.toneMapping = ACESFilmicToneMapping;
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = PCFSoftShadowMap;
    this.scene.background = BACKGROUND;
    this.scene.fog = new Fog(BACKGROUND, 9, 22);

    this.scene.add(new HemisphereLight(0xdde8ff, 0x3a3228, 1.1));
    this.sun = new DirectionalLight(0xfff2e0, 2.6);
    this.sun.castShadow = true;
    const size = options.shadowMapSize ?? (software ? 1024 : 2048);
    this.quality = { antialias: this.renderer.getContextAttributes().antialias === true, shadowMapSize: size, pixelRatio };
    this.sun.shadow.mapSize.set(size, size);
    const cam = this.sun.shadow.camera;
    cam.left = -2.5; cam.right = 2.5; cam.top = 2.5; cam.bottom = -2.5; cam.near = 0.5; cam.far = 15;
    this.sun.shadow.bias = -0.0005;
    this.sun.shadow.normalBias = 0.02;
    this.scene.add(this.sun, this.sun.target);
    this.followLight(new Vector3());

    this.floor = new Mesh(new CircleGeometry(12, 96), new MeshStandardMaterial({ color: 0x8a8f99, roughness: 0.9, metalness: 0 }));
    this.floor.name = 'Floor';
    this.floor.rotation.x = -Math.PI / 2;
    this.floor.receiveShadow = true;
    this.grid = new GridHelper(24, 48, 0x5c6270, 0x6c727e);
    this.grid.position.y = 0.001;
    this.scene.add(this.floor, this.grid);

    this.camera.position.set(0, 1.45, 3.8);
    this.camera.lookAt(0, 0.95, 0);
  }

  /** Keeps the shadow-casting light's small, sharp frustum over the dancer. */
  followLight(position: Vector3): void {
    this.sun.target.position.set(position.x, 0, position.z);
    this.sun.position.set(position.x, 0, position.z).add(this.sunOffset);
    this.sun.target.updateMatrixWorld();
  }

  /** Size in CSS pixels. */
  setSize(width: number, height: number): void {
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / Math.max(height, 1);
    this.camera.updateProjectionMatrix();
  }

  render(): void {
    this.renderer.render(this.scene, this.camera);
  }

  dispose(): void {
    this.floor.geometry.dispose();
    (this.floor.material as MeshStandardMaterial).dispose();
    this.grid.dispose();
    this.sun.shadow.map?.dispose();
    this.renderer.dispose();
  }
}
