// WebGL2 drawing layer over typed arrays; it knows nothing about the method.
//
// A Viewer draws one *scene* at a time on its canvas. A scene is built once
// from flat arrays (see the create* methods) and kept on the GPU, so
// switching between stage views costs one redraw:
//   - surface: triangles, flat shaded by a headlight (back faces bluish, so
//     an orientation problem or a uv fold-over shows), coloured by a mode
//     (plain, heat map of a scalar, uv checkerboard, palette id, quality);
//     wireframe and highlighted edges (features, cut, separatrices) are drawn
//     in the fragment shader from barycentric coordinates, so they are
//     antialiased, wider than WebGL's 1-pixel lines and exactly occluded.
//     Per triangle a 6-bit mask says which of its edges are highlighted
//     (bits 0–2, edge opposite corner k) and which are wireframe (bits 3–5);
//     a quad mesh drawn as triangle pairs hides its diagonals that way.
//   - lines: GL line segments of one colour (cross glyphs, uv feature lines);
//   - points: round points, one colour each (corners, cones, irregular vertices).
// An *overlay* ({ lines?: [], points?: [] }, `setOverlay`) is drawn over
// every scene: the page's edits (user features, strokes, the gesture going on).
//
// Camera (3D): orbit, pan and zoom, driven by `orbit`, `pan`, `zoom` and
// `frameScene` (controls.js turns pointer, wheel and key events into these).
// A flat (2D) viewer looks down the z axis and only pans and zooms (orbit
// pans). Redraws only when something changed.
//
// The viewer touches no DOM: it draws on an HTMLCanvasElement or an
// OffscreenCanvas and is told its size (`resize`), so it runs in the render
// worker (render-worker.js) as well as on the page.

import { multiply, perspective, rotationX, rotationY, translation } from './matrix.js';

/** The clear colour, also what tests compare pixels against. */
export const BACKGROUND = [22, 24, 29];

/** Surface colouring modes (uniform uColorMode). */
export const COLOR = { plain: 0, heat: 1, checker: 2, palette: 3, quality: 4 };

const SURFACE_VS = `#version 300 es
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in uint aFlags;
layout(location = 3) in vec2 aAux;
uniform mat4 uModelView;
uniform mat4 uProj;
out vec3 vNormal;
out vec3 vViewPos;
out vec3 vBary;
out vec2 vAux;
flat out uint vFlags;
flat out float vPatch;
void main() {
  vec4 p = uModelView * vec4(aPos, 1.0);
  vViewPos = p.xyz;
  vNormal = mat3(uModelView) * aNormal;   // rotation + translation only
  int corner = gl_VertexID % 3;            // unindexed: corners come in threes
  vBary = vec3(corner == 0, corner == 1, corner == 2);
  vFlags = aFlags;
  vAux = aAux;
  vPatch = aAux.x;
  gl_Position = uProj * p;
}`;

const SURFACE_FS = `#version 300 es
precision highp float;
precision highp int;
in vec3 vNormal;
in vec3 vViewPos;
in vec3 vBary;
in vec2 vAux;
flat in uint vFlags;
flat in float vPatch;
uniform bool uWire;
uniform bool uHighlight;
uniform vec3 uHighlightColor;
uniform int uColorMode;
uniform float uPixel;                      // device pixels per CSS pixel
out vec4 outColor;

// Coverage of a line of half-width w (device px) along the edge where b = 0.
float line(float b, float w) {
  float px = b / max(fwidth(b), 1e-6);
  return 1.0 - smoothstep(w - 0.75, w + 0.75, px);
}

// Diverging blue–white–red for t in [0, 1] (0.5 = white): the conformal factor.
vec3 diverging(float t) {
  vec3 blue = vec3(0.23, 0.30, 0.75), white = vec3(0.87, 0.87, 0.87), red = vec3(0.71, 0.02, 0.15);
  return t < 0.5 ? mix(blue, white, t * 2.0) : mix(white, red, t * 2.0 - 1.0);
}

// Red–yellow–green for t in [0, 1]: quality, bad to good.
vec3 quality(float t) {
  vec3 bad = vec3(0.84, 0.19, 0.15), mid = vec3(0.99, 0.85, 0.35), good = vec3(0.36, 0.72, 0.36);
  return t < 0.5 ? mix(bad, mid, t * 2.0) : mix(mid, good, t * 2.0 - 1.0);
}

vec3 palette(float id) {
  float h = fract(id * 0.618034);
  vec3 k = clamp(abs(fract(h + vec3(0.0, 2.0, 1.0) / 3.0) * 6.0 - 3.0) - 1.0, 0.0, 1.0);
  return mix(vec3(0.85), k, 0.45);
}

vec3 checker(vec2 uv) {
  vec2 cell = floor(uv);
  float parity = mod(cell.x + cell.y, 2.0);
  vec3 c = mix(vec3(0.93, 0.93, 0.90), vec3(0.95, 0.55, 0.25), parity);
  // Integer iso-lines: the quad mesh to be.
  vec2 d = abs(fract(uv + 0.5) - 0.5) / max(fwidth(uv), vec2(1e-6));
  float iso = 1.0 - smoothstep(0.5, 1.5, min(d.x, d.y));
  return mix(c, vec3(0.15, 0.15, 0.18), iso * 0.6);
}

void main() {
  vec3 n = normalize(vNormal);
  vec3 toEye = normalize(-vViewPos);
  if (!gl_FrontFacing) n = -n;
  float diffuse = abs(dot(n, toEye));
  float specular = pow(diffuse, 60.0) * 0.18;
  vec3 base = vec3(0.80, 0.78, 0.74);
  if (uColorMode == 1) base = diverging(vAux.x);
  else if (uColorMode == 2) base = checker(vAux);
  else if (uColorMode == 3) base = palette(vPatch);
  else if (uColorMode == 4) base = quality(vAux.x);
  if (!gl_FrontFacing) base = mix(base, vec3(0.30, 0.42, 0.85), 0.7);
  vec3 color = base * (0.22 + 0.78 * diffuse) + specular;

  float wire = 0.0;
  float highlight = 0.0;
  for (int k = 0; k < 3; k++) {
    if (uWire && (vFlags & (8u << k)) != 0u) wire = max(wire, line(vBary[k], 0.55 * uPixel));
    if (uHighlight && (vFlags & (1u << k)) != 0u) highlight = max(highlight, line(vBary[k], 1.6 * uPixel));
  }
  color = mix(color, vec3(0.10, 0.11, 0.14), wire * 0.7);
  color = mix(color, uHighlightColor, highlight);
  outColor = vec4(color, 1.0);
}`;

const POINT_VS = `#version 300 es
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aColor;
uniform mat4 uModelView;
uniform mat4 uProj;
uniform float uSize;
uniform float uLift;
out vec3 vColor;
void main() {
  gl_Position = uProj * (uModelView * vec4(aPos, 1.0));
  gl_Position.z -= uLift * gl_Position.w;  // in front of the surface it sits on
  gl_PointSize = uSize;
  vColor = aColor;
}`;

const POINT_FS = `#version 300 es
precision highp float;
in vec3 vColor;
out vec4 outColor;
void main() {
  float r = length(gl_PointCoord - 0.5) * 2.0;
  if (r > 1.0) discard;
  outColor = vec4(mix(vColor, vec3(0.05), smoothstep(0.62, 0.8, r)), 1.0);
}`;

const LINE_VS = `#version 300 es
layout(location = 0) in vec3 aPos;
uniform mat4 uModelView;
uniform mat4 uProj;
uniform float uLift;
void main() {
  gl_Position = uProj * (uModelView * vec4(aPos, 1.0));
  gl_Position.z -= uLift * gl_Position.w;
}`;

const LINE_FS = `#version 300 es
precision highp float;
uniform vec3 uColor;
out vec4 outColor;
void main() { outColor = vec4(uColor, 1.0); }`;

const FOV_Y = (40 * Math.PI) / 180;
const DEFAULT_YAW = -0.6;
const DEFAULT_PITCH = 0.3;

export class Viewer {
  /**
   * @param {HTMLCanvasElement | OffscreenCanvas} canvas
   * @param {{ flat?: boolean, warmUp?: boolean }} options flat: a 2D view (pan
   *   and zoom only); warmUp: compile the pipelines now (see #warmUp)
   */
  constructor(canvas, { flat = false, warmUp = true } = {}) {
    this.canvas = canvas;
    this.flat = flat;
    const gl = canvas.getContext('webgl2', { antialias: true, preserveDrawingBuffer: true });
    if (!gl) throw new Error('this browser has no WebGL2');
    this.gl = gl;
    this.surfaceProgram = program(gl, SURFACE_VS, SURFACE_FS);
    this.pointProgram = program(gl, POINT_VS, POINT_FS);
    this.lineProgram = program(gl, LINE_VS, LINE_FS);
    this.options = { wireframe: false, highlight: true, points: true, edits: true };
    this.scene = null;
    this.overlay = null;
    /** Called after each frame drawn with its camera: ({ modelView, proj, width, height }) in CSS pixels. */
    this.onDraw = null;
    this.camera = { target: [0, 0, 0], distance: 3, yaw: flat ? 0 : DEFAULT_YAW, pitch: flat ? 0 : DEFAULT_PITCH, radius: 1 };
    this.fitted = false; // the camera is where frameScene put it: no orbit, pan or zoom since
    // CSS pixels and device pixels per CSS pixel, until `resize` says otherwise.
    this.size = { width: canvas.width, height: canvas.height, dpr: 1 };
    this.dirty = true;
    this.frame = 0;
    if (warmUp) this.#warmUp();
    this.redraw();
  }

  /**
   * The canvas's displayed size in CSS pixels and its device pixel ratio. A
   * camera the user has not moved since it was fitted is fitted again.
   */
  resize({ width, height, dpr = 1 }) {
    const { size } = this;
    if (size.width === width && size.height === height && size.dpr === dpr) return;
    this.size = { width, height, dpr };
    if (this.fitted) this.frameScene();
    else this.redraw();
  }

  /**
   * Draws a one-triangle scene once, now: drivers (and software WebGL
   * above all) compile a program's pipeline at its first draw, which would
   * otherwise delay the first real mesh.
   */
  #warmUp() {
    const triangle = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]);
    const scene = {
      surface: this.createSurface({ positions: triangle, triangles: new Uint32Array([0, 1, 2]) }),
      lines: [this.createLines(triangle.subarray(0, 6), [0, 0, 0])],
      points: [this.createPoints(triangle.subarray(0, 3), new Float32Array([0, 0, 0]))],
    };
    this.scene = scene;
    this.drawNow();
    this.scene = null;
    this.disposeScene(scene);
  }

  /**
   * A triangle surface on the GPU.
   * @param {object} s
   * @param {Float32Array} s.positions 3 per vertex
   * @param {Uint32Array} s.triangles 3 per face
   * @param {Uint32Array} [s.flags] per triangle: highlight bits 0–2, wireframe bits 3–5 (default: all wireframe)
   * @param {Float32Array} [s.aux] 2 per triangle corner (colour inputs of the mode)
   * @param {number} [s.colorMode] one of COLOR
   * @param {number[]} [s.highlightColor] rgb in [0, 1]
   */
  createSurface({ positions, triangles, flags, aux, colorMode = COLOR.plain, highlightColor = [1.0, 0.47, 0.16] }) {
    const gl = this.gl;
    const corners = triangles.length;
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const buffers = [
      attribute(gl, 0, 3, unweld(positions, triangles)),
      attribute(gl, 1, 3, flatNormals(positions, triangles)),
    ];
    const perCorner = new Uint32Array(corners);
    for (let c = 0; c < corners; c++) perCorner[c] = flags ? flags[(c / 3) | 0] : 0b111000;
    const flagBuffer = buffer(gl, perCorner);
    gl.enableVertexAttribArray(2);
    gl.vertexAttribIPointer(2, 1, gl.UNSIGNED_INT, 0, 0);
    buffers.push(flagBuffer, attribute(gl, 3, 2, aux ?? new Float32Array(corners * 2)));
    gl.bindVertexArray(null);
    return { vao, buffers, count: corners, colorMode, highlightColor, bounds: bounds(positions) };
  }

  /** Line segments: `positions` holds 2 endpoints (6 floats) per segment. */
  createLines(positions, color) {
    const gl = this.gl;
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const buffers = [attribute(gl, 0, 3, positions)];
    gl.bindVertexArray(null);
    return { vao, buffers, count: positions.length / 3, color };
  }

  /** Points: 3 floats of position and 3 of colour (in [0, 1]) per point. */
  createPoints(positions, colors, size = 8) {
    const gl = this.gl;
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const buffers = [attribute(gl, 0, 3, positions), attribute(gl, 1, 3, colors)];
    gl.bindVertexArray(null);
    return { vao, buffers, count: positions.length / 3, size };
  }

  /** Frees a scene's GPU buffers ({ surface?, lines?: [], points?: [] }). */
  disposeScene(scene) {
    if (!scene) return;
    const gl = this.gl;
    for (const part of [scene.surface, ...(scene.lines ?? []), ...(scene.points ?? [])]) {
      if (!part) continue;
      part.buffers.forEach((b) => gl.deleteBuffer(b));
      gl.deleteVertexArray(part.vao);
    }
  }

  /**
   * Shows a scene; with `frame`, the camera is fitted to it. The same scene
   * again is not redrawn: a frame of a large mesh is expensive in software WebGL.
   */
  setScene(scene, { frame = false } = {}) {
    const changed = scene !== this.scene;
    this.scene = scene;
    if (frame) this.frameScene();
    else if (changed) this.redraw();
  }

  /** Shows `overlay` ({ lines?, points? }) over every scene, freeing the previous one; null: none. */
  setOverlay(overlay) {
    if (this.overlay === overlay) return;
    this.disposeScene(this.overlay);
    this.overlay = overlay;
    this.redraw();
  }

  /** Changes display options ({ wireframe, highlight, points, edits }) and redraws. */
  setOptions(options) {
    Object.assign(this.options, options);
    this.redraw();
  }

  /** Fits the camera to the scene, default angles. */
  frameScene() {
    const cam = this.camera;
    cam.yaw = this.flat ? 0 : DEFAULT_YAW;
    cam.pitch = this.flat ? 0 : DEFAULT_PITCH;
    const b = this.scene?.surface?.bounds;
    if (b) {
      cam.target = [...b.center];
      cam.radius = b.radius;
    }
    // The bounding sphere is generous for most shapes; frame a bit tighter.
    // A narrow canvas fits the sphere in its horizontal field of view.
    const aspect = Math.max(1e-3, this.size.width / Math.max(1, this.size.height));
    const fov = Math.min(FOV_Y, 2 * Math.atan(Math.tan(FOV_Y / 2) * aspect));
    cam.distance = (cam.radius / Math.sin(fov / 2)) * 0.9;
    if (this.flat && b?.half) {
      // A flat view fits the rectangle, in both directions, with a margin.
      const t = Math.tan(FOV_Y / 2);
      cam.distance = 1.08 * Math.max(b.half[1] / t, b.half[0] / (t * aspect), cam.radius * 0.05);
    }
    this.fitted = true;
    this.redraw();
  }

  /** Schedules one redraw on the next animation frame. */
  redraw() {
    this.dirty = true;
    if (!this.frame) this.frame = nextFrame(() => this.#draw());
  }

  /** Draws now (e.g. before reading pixels for a screenshot). */
  drawNow() {
    this.dirty = true;
    this.#draw();
  }

  #draw() {
    this.frame = 0;
    if (!this.dirty) return;
    this.dirty = false;
    const { gl, canvas } = this;
    const dpr = this.size.dpr;
    const width = Math.max(1, Math.round(this.size.width * dpr));
    const height = Math.max(1, Math.round(this.size.height * dpr));
    if (canvas.width !== width || canvas.height !== height) {
      canvas.width = width;
      canvas.height = height;
    }
    gl.viewport(0, 0, width, height);
    gl.clearColor(BACKGROUND[0] / 255, BACKGROUND[1] / 255, BACKGROUND[2] / 255, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const scene = this.scene;
    if (!scene) return;

    const cam = this.camera;
    const near = Math.max(cam.distance - cam.radius * 1.5, cam.radius * 1e-3);
    const far = cam.distance + cam.radius * 1.5;
    const proj = perspective(FOV_Y, width / height, near, far);
    const modelView = this.#modelView();
    const use = (p) => {
      gl.useProgram(p.program);
      gl.uniformMatrix4fv(p.uniform('uModelView'), false, modelView);
      gl.uniformMatrix4fv(p.uniform('uProj'), false, proj);
      return p;
    };

    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);
    const s = scene.surface;
    if (s) {
      const p = use(this.surfaceProgram);
      gl.uniform1i(p.uniform('uWire'), this.options.wireframe || scene.wireframe ? 1 : 0);
      gl.uniform1i(p.uniform('uHighlight'), this.options.highlight ? 1 : 0);
      gl.uniform3fv(p.uniform('uHighlightColor'), s.highlightColor);
      gl.uniform1i(p.uniform('uColorMode'), s.colorMode);
      gl.uniform1f(p.uniform('uPixel'), dpr);
      gl.bindVertexArray(s.vao);
      gl.drawArrays(gl.TRIANGLES, 0, s.count);
    }
    // Flat views draw their lines on top of the triangles.
    if (this.flat) gl.disable(gl.DEPTH_TEST);
    for (const l of scene.lines ?? []) {
      const p = use(this.lineProgram);
      gl.uniform1f(p.uniform('uLift'), 0.0015);
      gl.uniform3fv(p.uniform('uColor'), l.color);
      gl.bindVertexArray(l.vao);
      gl.drawArrays(gl.LINES, 0, l.count);
    }
    const drawPoints = (list, lift) => {
      for (const pts of list ?? []) {
        const p = use(this.pointProgram);
        gl.uniform1f(p.uniform('uLift'), lift);
        gl.uniform1f(p.uniform('uSize'), pts.size * dpr);
        gl.bindVertexArray(pts.vao);
        gl.drawArrays(gl.POINTS, 0, pts.count);
      }
    };
    if (this.options.points) drawPoints(scene.points, 0.003);
    const overlay = this.options.edits ? this.overlay : null;
    if (overlay) {
      // Lifted further: the overlay lies on the input mesh, which the stage
      // surfaces (re-tessellated, quads) only approximate.
      for (const l of overlay.lines ?? []) {
        const p = use(this.lineProgram);
        gl.uniform1f(p.uniform('uLift'), 0.006);
        gl.uniform3fv(p.uniform('uColor'), l.color);
        gl.bindVertexArray(l.vao);
        gl.drawArrays(gl.LINES, 0, l.count);
      }
      drawPoints(overlay.points, 0.008);
    }
    gl.bindVertexArray(null);
    this.onDraw?.({ modelView, proj, width: this.size.width, height: this.size.height });
  }

  #modelView() {
    const { target, distance, yaw, pitch } = this.camera;
    let m = translation(0, 0, -distance);
    m = multiply(m, rotationX(pitch));
    m = multiply(m, rotationY(-yaw));
    return multiply(m, translation(-target[0], -target[1], -target[2]));
  }

  /** Moves the target by (dx, dy) CSS pixels in the view plane. */
  pan(dx, dy) {
    const cam = this.camera;
    const perPixel = (2 * cam.distance * Math.tan(FOV_Y / 2)) / Math.max(1, this.size.height);
    const m = this.#modelView();
    // Rows of the rotation are the camera's right and up axes in model space.
    const right = [m[0], m[4], m[8]];
    const up = [m[1], m[5], m[9]];
    for (let i = 0; i < 3; i++) cam.target[i] += (-dx * right[i] + dy * up[i]) * perPixel;
    this.fitted = false;
    this.redraw();
  }

  /** Turns the camera by (dx, dy) CSS pixels of drag; a flat viewer pans instead. */
  orbit(dx, dy) {
    if (this.flat) {
      this.pan(dx, dy);
      return;
    }
    const cam = this.camera;
    cam.yaw -= dx * 0.008;
    cam.pitch = Math.max(-1.55, Math.min(1.55, cam.pitch + dy * 0.008));
    this.fitted = false;
    this.redraw();
  }

  /** Moves the camera `factor` times as far from the target. */
  zoom(factor) {
    const cam = this.camera;
    cam.distance = Math.max(cam.radius * 0.02, Math.min(cam.radius * 50, cam.distance * factor));
    this.fitted = false;
    this.redraw();
  }
}

/** requestAnimationFrame, which dedicated workers have too; a timer where they do not. */
export const nextFrame = (callback) =>
  typeof requestAnimationFrame === 'function' ? requestAnimationFrame(callback) : setTimeout(callback, 16);

// ---- mesh arrays ----------------------------------------------------------

/** One position per triangle corner, so each corner can carry its own normal and barycentric. */
function unweld(positions, triangles) {
  const out = new Float32Array(triangles.length * 3);
  for (let c = 0; c < triangles.length; c++) {
    const v = 3 * triangles[c];
    out[3 * c] = positions[v];
    out[3 * c + 1] = positions[v + 1];
    out[3 * c + 2] = positions[v + 2];
  }
  return out;
}

function flatNormals(positions, triangles) {
  const out = new Float32Array(triangles.length * 3);
  for (let f = 0; f < triangles.length / 3; f++) {
    const a = 3 * triangles[3 * f];
    const b = 3 * triangles[3 * f + 1];
    const c = 3 * triangles[3 * f + 2];
    const ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1], uz = positions[b + 2] - positions[a + 2];
    const vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1], vz = positions[c + 2] - positions[a + 2];
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    for (let k = 0; k < 3; k++) {
      out[9 * f + 3 * k] = nx;
      out[9 * f + 3 * k + 1] = ny;
      out[9 * f + 3 * k + 2] = nz;
    }
  }
  return out;
}

/**
 * Per triangle, bit k set when the edge opposite corner k is one of
 * `edges` (vertex pairs), and `wire` (bits 3–5) or'ed in.
 */
export function edgeFlags(vertexCount, triangles, edges, wire = 0b111000) {
  const key = (a, b) => (a < b ? a * vertexCount + b : b * vertexCount + a);
  const marked = new Set();
  for (let i = 0; i < edges.length; i += 2) marked.add(key(edges[i], edges[i + 1]));
  const faces = triangles.length / 3;
  const out = new Uint32Array(faces);
  for (let f = 0; f < faces; f++) {
    let mask = typeof wire === 'number' ? wire : wire[f];
    for (let k = 0; k < 3; k++) {
      const a = triangles[3 * f + ((k + 1) % 3)];
      const b = triangles[3 * f + ((k + 2) % 3)];
      if (marked.has(key(a, b))) mask |= 1 << k;
    }
    out[f] = mask;
  }
  return out;
}

/**
 * Quads (4 indices each) as triangle pairs (0 1 2) (0 2 3), and per triangle
 * the wireframe bits of its two quad edges; the diagonal a–c (opposite
 * corner 1 of the first triangle, corner 2 of the second) stays hidden.
 */
export function triangulateQuads(quads) {
  const n = quads.length / 4;
  const triangles = new Uint32Array(6 * n);
  const wire = new Uint32Array(2 * n);
  for (let q = 0; q < n; q++) {
    const [a, b, c, d] = [quads[4 * q], quads[4 * q + 1], quads[4 * q + 2], quads[4 * q + 3]];
    triangles.set([a, b, c, a, c, d], 6 * q);
    wire[2 * q] = (8 << 0) | (8 << 2);
    wire[2 * q + 1] = (8 << 0) | (8 << 1);
  }
  return { triangles, wire };
}

export function bounds(positions) {
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      const x = positions[i + k];
      if (x < min[k]) min[k] = x;
      if (x > max[k]) max[k] = x;
    }
  }
  if (!(min[0] <= max[0])) return { center: [0, 0, 0], radius: 1 };
  const center = min.map((m, k) => (m + max[k]) / 2);
  const radius = Math.max(1e-9, 0.5 * Math.hypot(max[0] - min[0], max[1] - min[1], max[2] - min[2]));
  return { center, radius, half: [0.5 * (max[0] - min[0]), 0.5 * (max[1] - min[1])] };
}

// ---- GL helpers -------------------------------------------------------------

function buffer(gl, data) {
  const b = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, b);
  gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
  return b;
}

function attribute(gl, location, size, data) {
  const b = buffer(gl, data);
  gl.enableVertexAttribArray(location);
  gl.vertexAttribPointer(location, size, gl.FLOAT, false, 0, 0);
  return b;
}

function program(gl, vsSource, fsSource) {
  const compile = (type, source) => {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(`shader: ${gl.getShaderInfoLog(s)}`);
    return s;
  };
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl.VERTEX_SHADER, vsSource));
  gl.attachShader(p, compile(gl.FRAGMENT_SHADER, fsSource));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`program: ${gl.getProgramInfoLog(p)}`);
  const uniforms = new Map();
  return {
    program: p,
    uniform: (name) => {
      if (!uniforms.has(name)) uniforms.set(name, gl.getUniformLocation(p, name));
      return uniforms.get(name);
    },
  };
}
