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
//   { type: 'edits', features, strokes }  the page's edits, drawn over every 3D
//                                   scene: features, vertex pairs of the input
//                                   mesh (Uint32Array); strokes, flat xyz polylines
//   { type: 'preview', points, segments, anchor }  the edit gesture going on:
//                                   a polyline (or segment pairs with `segments`),
//                                   flat xyz, and a marked point [x, y, z] or null
// renderer → page:
//   { type: 'drawn', seq }          show `seq` is on screen (both views)
//   { type: 'camera', camera }      after each 3D frame: { modelView, proj, width,
//                                   height }, what the page's picking unprojects with
//   { type: 'png', blob }
//   { type: 'error', message }      nothing can be drawn (no WebGL2)
//
// Scenes are built lazily, the first time their stage is shown, and kept
// until the next mesh or result, so switching tabs costs one redraw. The
// edits overlay is separate from the scenes: it stays over every stage.

import { Viewer, nextFrame } from './viewer.js';
import { buildFlatScene, buildScene } from './scenes.js';

/** The stages with a flat view next to the 3D one. */
const FLAT_STAGES = ['cut', 'param'];

/** Overlay colours: user feature edges, strokes, the gesture going on. */
const EDIT_COLORS = { feature: [1.0, 0.3, 0.85], stroke: [0.2, 0.95, 0.95], preview: [1.0, 1.0, 0.55] };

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
    this.edits = { features: new Uint32Array(0), strokes: [] };
    this.preview = null;
    try {
      // The flat view is first needed after a run: its pipelines compile then,
      // not at start, where they would compete with the first run for the CPU.
      this.viewers = { view: new Viewer(canvases.view), view2d: new Viewer(canvases.view2d, { flat: true, warmUp: false }) };
      this.viewers.view.onDraw = ({ modelView, proj, width, height }) =>
        post({ type: 'camera', camera: { modelView: Array.from(modelView), proj: Array.from(proj), width, height } });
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
        this.edits = { features: new Uint32Array(0), strokes: [] };
        this.preview = null;
        this.#overlay();
        break;
      case 'result':
        // A re-solve of the same mesh (an edit) replaces every stage's scene.
        this.#retireScenes();
        this.data.result = message.result;
        break;
      case 'edits':
        this.edits = { features: message.features, strokes: message.strokes };
        this.#overlay();
        break;
      case 'preview':
        this.preview = message.points?.length || message.anchor ? message : null;
        this.#overlay();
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

  /** Rebuilds the 3D view's overlay from the edits and the preview. */
  #overlay() {
    const { view } = this.viewers;
    const positions = this.data.mesh?.positions;
    if (!positions) {
      view.setOverlay(null);
      return;
    }
    const lines = [];
    const points = [];
    const add = (segments, vertices, color, size) => {
      if (segments.length) lines.push(view.createLines(segments, color));
      if (vertices.length) points.push(view.createPoints(vertices, fill(vertices.length / 3, color), size));
    };
    const f = this.edits.features;
    const segments = new Float32Array(f.length * 3);
    for (let i = 0; i < f.length; i++) segments.set(positions.subarray(3 * f[i], 3 * f[i] + 3), 3 * i);
    add(segments, segments, EDIT_COLORS.feature, 4);
    for (const s of this.edits.strokes) add(polylineSegments(s), Float32Array.from(s), EDIT_COLORS.stroke, 4);
    const p = this.preview;
    if (p) {
      const pts = Float32Array.from(p.points ?? []);
      add(p.segments ? pts : polylineSegments(pts), pts, EDIT_COLORS.preview, 5);
      if (p.anchor) points.push(view.createPoints(Float32Array.from(p.anchor), Float32Array.from(EDIT_COLORS.preview), 11));
    }
    view.setOverlay(lines.length || points.length ? { lines, points } : null);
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

/** A polyline's segments (2 endpoints each), flat xyz. */
function polylineSegments(points) {
  const n = points.length / 3;
  const out = new Float32Array(Math.max(0, n - 1) * 6);
  for (let i = 0; i + 1 < n; i++) {
    for (let k = 0; k < 6; k++) out[6 * i + k] = points[3 * i + k];
  }
  return out;
}

/** `count` copies of an rgb colour, flat. */
function fill(count, color) {
  const out = new Float32Array(count * 3);
  for (let i = 0; i < count; i++) out.set(color, 3 * i);
  return out;
}
