// The page's drawing: the 3D view and the flat (2D) view, each a Viewer, and
// the stage scenes built for them. It runs in the render worker
// (render-worker.js) on the two canvases, which the page hands over as
// OffscreenCanvases, so drawing never blocks the page: without a GPU, WebGL
// is software (SwiftShader) and one frame of a 15k-triangle mesh takes it
// 50–300 ms, and the browser's compositor waits for every frame of a canvas
// on the page's own thread. A browser that cannot hand a canvas to a worker
// runs the renderer on the page instead (same messages, called directly).
//
// Messages, page → renderer:
//   { type: 'mesh', mesh }          a new input mesh ({ positions, triangles,
//                                   featureEdges, corners }): every scene goes
//                                   (the old ones stay on screen until the next show)
//   { type: 'result', result }      the method's output for it ({ arrays,
//                                   patchCount, conformalRange })
//   { type: 'show', seq, stage, frame, jacobian, original }
//                                   draw `stage` (fitting the camera with `frame`);
//                                   `original`: stage 1 shows the mesh as read,
//                                   not the re-tessellated one the method ran on
//   { type: 'resize', view, size }  view: 'view' (3D) or 'view2d' (flat);
//                                   size: { width, height, dpr } in CSS pixels
//   { type: 'camera', view, op, args }   op: 'orbit', 'pan', 'zoom', 'frame'
//   { type: 'options', options }    { wireframe, highlight, points }
//   { type: 'png' }                 the 3D view as a PNG
// renderer → page:
//   { type: 'drawn', seq }          show `seq` is on screen (both views)
//   { type: 'png', blob }
//   { type: 'error', message }      nothing can be drawn (no WebGL2)
//
// Scenes are built lazily, the first time their stage is shown, and kept
// until the next mesh, so switching tabs costs one redraw.

import { Viewer, nextFrame } from './viewer.js';
import { buildFlatScene, buildScene } from './scenes.js';

/** The stages with a flat view next to the 3D one. */
const FLAT_STAGES = ['cut', 'param'];

export class Renderer {
  /**
   * @param {{ view: HTMLCanvasElement | OffscreenCanvas, view2d: HTMLCanvasElement | OffscreenCanvas }} canvases
   * @param {(message: object) => void} post where the renderer's messages go
   */
  constructor(canvases, post) {
    this.post = post;
    this.data = { mesh: null, result: null };
    this.scenes = new Map(); // stage → 3D scene
    this.flatScenes = new Map(); // stage → 2D scene
    this.retired = []; // scenes of the previous mesh, freed at the next show
    this.viewers = null;
    try {
      // The flat view is first needed after a run: its pipelines compile then,
      // not at start, where they would compete with the first run for the CPU.
      this.viewers = { view: new Viewer(canvases.view), view2d: new Viewer(canvases.view2d, { flat: true, warmUp: false }) };
    } catch (error) {
      post({ type: 'error', message: error.message });
    }
  }

  handle(message) {
    if (!this.viewers) return;
    const { view, view2d } = this.viewers;
    switch (message.type) {
      case 'mesh':
        this.#retireScenes();
        this.data = { mesh: message.mesh, result: null };
        break;
      case 'result':
        this.data.result = message.result;
        break;
      case 'show':
        this.#show(message);
        break;
      case 'resize':
        this.viewers[message.view]?.resize(message.size);
        break;
      case 'camera': {
        const viewer = this.viewers[message.view];
        if (message.op === 'frame') viewer?.frameScene();
        else if (['orbit', 'pan', 'zoom'].includes(message.op)) viewer?.[message.op](...message.args);
        break;
      }
      case 'options':
        view.setOptions(message.options);
        view2d.setOptions(message.options);
        break;
      case 'png':
        this.#png();
        break;
    }
  }

  #show({ seq, stage, frame, jacobian, original }) {
    const { view, view2d } = this.viewers;
    if (stage === 'input' && original) stage = 'original';
    // The quad scene is coloured by the scaled Jacobian or not: rebuild it when that changed.
    const quad = this.scenes.get('quad');
    if (quad && quad.jacobian !== jacobian) {
      view.disposeScene(quad);
      this.scenes.delete('quad');
    }
    const scene = this.#scene(stage, jacobian) ?? (stage === 'input' ? null : this.#scene('input'));
    // The camera is fitted to the first scene, and whenever the page asks.
    view.setScene(scene, { frame: frame || (!view.scene && !!scene) });
    const flat = FLAT_STAGES.includes(stage) ? this.#flatScene(stage) : null;
    if (flat) view2d.setScene(flat, { frame: true });
    this.#freeRetired();
    // The viewers draw at the next animation frame, as they always do: a frame
    // drawn outside one can be dropped while the compositor still holds the
    // previous one. The frame after that one comes once it has been taken.
    nextFrame(() => nextFrame(() => this.post({ type: 'drawn', seq })));
  }

  #scene(stage, jacobian = false) {
    if (!this.scenes.has(stage)) {
      const scene = buildScene(this.viewers.view, stage, this.data, { jacobian });
      if (!scene) return null;
      scene.jacobian = jacobian; // what the quad scene was coloured by
      this.scenes.set(stage, scene);
    }
    return this.scenes.get(stage);
  }

  #flatScene(stage) {
    if (!this.flatScenes.has(stage)) {
      const scene = buildFlatScene(this.viewers.view2d, stage, this.data);
      if (!scene) return null;
      this.flatScenes.set(stage, scene);
    }
    return this.flatScenes.get(stage);
  }

  #retireScenes() {
    const { view, view2d } = this.viewers;
    for (const scene of this.scenes.values()) this.retired.push({ viewer: view, scene });
    for (const scene of this.flatScenes.values()) this.retired.push({ viewer: view2d, scene });
    this.scenes.clear();
    this.flatScenes.clear();
  }

  /** Frees the previous mesh's scenes; a viewer still showing one (the hidden flat view) shows nothing. */
  #freeRetired() {
    for (const { viewer, scene } of this.retired) {
      if (viewer.scene === scene) viewer.setScene(null);
      viewer.disposeScene(scene);
    }
    this.retired = [];
  }

  async #png() {
    const { view } = this.viewers;
    view.drawNow();
    const canvas = view.canvas;
    const blob = canvas.convertToBlob
      ? await canvas.convertToBlob({ type: 'image/png' }) // OffscreenCanvas
      : await new Promise((resolve) => canvas.toBlob(resolve, 'image/png'));
    this.post({ type: 'png', blob });
  }
}
