// WebGL2 mesh viewer: a thin drawing layer over typed arrays.
//
// It knows nothing about the method: a stage hands it flat arrays
// (positions: Float32Array, 3 per vertex; triangles: Uint32Array, 3 per face;
// featureEdges: Uint32Array, 2 per edge; corners: Uint32Array) and it draws
//   - the surface, flat or smooth shaded by a headlight (back faces bluish, so
//     an orientation problem shows);
//   - a wireframe and the feature edges, both in the fragment shader from
//     barycentric coordinates (no line primitives: lines stay antialiased and
//     wider than WebGL's 1-pixel limit, and occlusion is exact);
//   - corners as round points.
// Per triangle a 6-bit mask says which of its edges are feature edges (bits
// 0–2) and which wireframe edges are shown (bits 3–5); a quad mesh drawn as
// triangle pairs later hides its diagonals by clearing those bits.
//
// Camera: orbit (drag), pan (right/middle drag or Shift+drag, two fingers),
// zoom (wheel, pinch); keyboard when the canvas has focus: arrows orbit,
// Shift+arrows pan, +/− zoom, 0 resets. Redraws only when something changed.

/** The clear colour, also what tests compare pixels against. */
export const BACKGROUND = [22, 24, 29];

const SURFACE_VS = `#version 300 es
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in uint aFlags;
uniform mat4 uModelView;
uniform mat4 uProj;
out vec3 vNormal;
out vec3 vViewPos;
out vec3 vBary;
flat out uint vFlags;
void main() {
  vec4 p = uModelView * vec4(aPos, 1.0);
  vViewPos = p.xyz;
  vNormal = mat3(uModelView) * aNormal;   // rotation + translation only
  int corner = gl_VertexID % 3;            // unindexed: corners come in threes
  vBary = vec3(corner == 0, corner == 1, corner == 2);
  vFlags = aFlags;
  gl_Position = uProj * p;
}`;

const SURFACE_FS = `#version 300 es
precision highp float;
precision highp int;
in vec3 vNormal;
in vec3 vViewPos;
in vec3 vBary;
flat in uint vFlags;
uniform bool uWire;
uniform bool uFeatures;
uniform float uPixel;                      // device pixels per CSS pixel
out vec4 outColor;

// Coverage of a line of half-width w (device px) along the edge where b = 0.
float line(float b, float w) {
  float px = b / max(fwidth(b), 1e-6);
  return 1.0 - smoothstep(w - 0.75, w + 0.75, px);
}

void main() {
  vec3 n = normalize(vNormal);
  vec3 toEye = normalize(-vViewPos);
  if (!gl_FrontFacing) n = -n;
  float diffuse = max(dot(n, toEye), 0.0);
  float specular = pow(diffuse, 60.0) * 0.22;
  vec3 base = gl_FrontFacing ? vec3(0.80, 0.78, 0.74) : vec3(0.42, 0.52, 0.78);
  vec3 color = base * (0.16 + 0.84 * diffuse) + specular;

  float wire = 0.0;
  float feature = 0.0;
  for (int k = 0; k < 3; k++) {
    if (uWire && (vFlags & (8u << k)) != 0u) wire = max(wire, line(vBary[k], 0.55 * uPixel));
    if (uFeatures && (vFlags & (1u << k)) != 0u) feature = max(feature, line(vBary[k], 1.6 * uPixel));
  }
  color = mix(color, vec3(0.10, 0.11, 0.14), wire * 0.75);
  color = mix(color, vec3(1.00, 0.47, 0.16), feature);
  outColor = vec4(color, 1.0);
}`;

const POINT_VS = `#version 300 es
layout(location = 0) in vec3 aPos;
uniform mat4 uModelView;
uniform mat4 uProj;
uniform float uSize;
void main() {
  gl_Position = uProj * (uModelView * vec4(aPos, 1.0));
  gl_Position.z -= 0.002 * gl_Position.w;  // in front of the surface it sits on
  gl_PointSize = uSize;
}`;

const POINT_FS = `#version 300 es
precision highp float;
out vec4 outColor;
void main() {
  float r = length(gl_PointCoord - 0.5) * 2.0;
  if (r > 1.0) discard;
  outColor = vec4(mix(vec3(1.0, 0.86, 0.25), vec3(0.12, 0.08, 0.02), smoothstep(0.62, 0.78, r)), 1.0);
}`;

const FOV_Y = (40 * Math.PI) / 180;

export class Viewer {
  /** @param {HTMLCanvasElement} canvas */
  constructor(canvas) {
    this.canvas = canvas;
    const gl = canvas.getContext('webgl2', { antialias: true, preserveDrawingBuffer: true });
    if (!gl) throw new Error('this browser has no WebGL2');
    this.gl = gl;
    this.surfaceProgram = program(gl, SURFACE_VS, SURFACE_FS);
    this.pointProgram = program(gl, POINT_VS, POINT_FS);
    this.options = { wireframe: false, features: true, corners: true, smooth: false };
    this.mesh = null;
    this.camera = { target: [0, 0, 0], distance: 3, yaw: -0.6, pitch: 0.3, radius: 1 };
    this.dirty = true;
    this.frame = 0;
    this.#listen();
    new ResizeObserver(() => this.redraw()).observe(canvas);
    this.redraw();
  }

  /**
   * Shows a mesh. Arrays are read, not kept (except positions and triangles
   * for a shading change); the view is framed on the new mesh.
   */
  setMesh({ positions, triangles, featureEdges = new Uint32Array(), corners = new Uint32Array() }) {
    const gl = this.gl;
    this.#release();
    const faceCount = triangles.length / 3;
    const corner = unweld(positions, triangles);
    const flags = triangleFlags(positions.length / 3, triangles, featureEdges);
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const posBuffer = buffer(gl, corner);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
    const normalBuffer = buffer(gl, this.#normals(positions, triangles));
    gl.enableVertexAttribArray(1);
    gl.vertexAttribPointer(1, 3, gl.FLOAT, false, 0, 0);
    const flagBuffer = buffer(gl, flags);
    gl.enableVertexAttribArray(2);
    gl.vertexAttribIPointer(2, 1, gl.UNSIGNED_INT, 0, 0);

    const cornerPositions = new Float32Array(corners.length * 3);
    corners.forEach((v, i) => cornerPositions.set(positions.subarray(3 * v, 3 * v + 3), 3 * i));
    const pointVao = gl.createVertexArray();
    gl.bindVertexArray(pointVao);
    const pointBuffer = buffer(gl, cornerPositions);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
    gl.bindVertexArray(null);

    this.mesh = {
      positions, triangles, faceCount, vao, pointVao, pointCount: corners.length,
      buffers: [posBuffer, normalBuffer, flagBuffer, pointBuffer], normalBuffer,
    };
    this.frameMesh();
  }

  /** Changes display options ({ wireframe, features, corners, smooth }) and redraws. */
  setOptions(options) {
    const smoothChanged = 'smooth' in options && options.smooth !== this.options.smooth;
    Object.assign(this.options, options);
    if (smoothChanged && this.mesh) {
      const gl = this.gl;
      gl.bindBuffer(gl.ARRAY_BUFFER, this.mesh.normalBuffer);
      gl.bufferData(gl.ARRAY_BUFFER, this.#normals(this.mesh.positions, this.mesh.triangles), gl.STATIC_DRAW);
    }
    this.redraw();
  }

  /** Frames the current mesh: centred, fitting the view, default angles. */
  frameMesh() {
    const cam = this.camera;
    cam.yaw = -0.6;
    cam.pitch = 0.3;
    if (this.mesh) {
      const { center, radius } = bounds(this.mesh.positions);
      cam.target = center;
      cam.radius = radius;
    }
    // The bounding sphere is generous for most shapes; frame a bit tighter.
    cam.distance = (cam.radius / Math.sin(FOV_Y / 2)) * 0.9;
    this.redraw();
  }

  /** Schedules one redraw on the next animation frame. */
  redraw() {
    this.dirty = true;
    if (!this.frame) this.frame = requestAnimationFrame(() => this.#draw());
  }

  #normals(positions, triangles) {
    return this.options.smooth ? smoothNormals(positions, triangles) : flatNormals(positions, triangles);
  }

  #release() {
    if (!this.mesh) return;
    const gl = this.gl;
    this.mesh.buffers.forEach((b) => gl.deleteBuffer(b));
    gl.deleteVertexArray(this.mesh.vao);
    gl.deleteVertexArray(this.mesh.pointVao);
    this.mesh = null;
  }

  #draw() {
    this.frame = 0;
    if (!this.dirty) return;
    this.dirty = false;
    const { gl, canvas } = this;
    const dpr = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(canvas.clientWidth * dpr));
    const height = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== width || canvas.height !== height) {
      canvas.width = width;
      canvas.height = height;
    }
    gl.viewport(0, 0, width, height);
    gl.clearColor(BACKGROUND[0] / 255, BACKGROUND[1] / 255, BACKGROUND[2] / 255, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!this.mesh) return;

    const cam = this.camera;
    const near = Math.max(cam.distance - cam.radius * 1.5, cam.radius * 1e-3);
    const far = cam.distance + cam.radius * 1.5;
    const proj = perspective(FOV_Y, width / height, near, far);
    const modelView = this.#modelView();

    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);
    let p = this.surfaceProgram;
    gl.useProgram(p.program);
    gl.uniformMatrix4fv(p.uniform('uModelView'), false, modelView);
    gl.uniformMatrix4fv(p.uniform('uProj'), false, proj);
    gl.uniform1i(p.uniform('uWire'), this.options.wireframe ? 1 : 0);
    gl.uniform1i(p.uniform('uFeatures'), this.options.features ? 1 : 0);
    gl.uniform1f(p.uniform('uPixel'), dpr);
    gl.bindVertexArray(this.mesh.vao);
    gl.drawArrays(gl.TRIANGLES, 0, this.mesh.faceCount * 3);

    if (this.options.corners && this.mesh.pointCount > 0) {
      p = this.pointProgram;
      gl.useProgram(p.program);
      gl.uniformMatrix4fv(p.uniform('uModelView'), false, modelView);
      gl.uniformMatrix4fv(p.uniform('uProj'), false, proj);
      gl.uniform1f(p.uniform('uSize'), 7 * dpr);
      gl.bindVertexArray(this.mesh.pointVao);
      gl.drawArrays(gl.POINTS, 0, this.mesh.pointCount);
    }
    gl.bindVertexArray(null);
  }

  #modelView() {
    const { target, distance, yaw, pitch } = this.camera;
    let m = translation(0, 0, -distance);
    m = multiply(m, rotationX(pitch));
    m = multiply(m, rotationY(-yaw));
    return multiply(m, translation(-target[0], -target[1], -target[2]));
  }

  /** Moves the target by (dx, dy) CSS pixels in the view plane. */
  #pan(dx, dy) {
    const cam = this.camera;
    const perPixel = (2 * cam.distance * Math.tan(FOV_Y / 2)) / Math.max(1, this.canvas.clientHeight);
    const m = this.#modelView();
    // Rows of the rotation are the camera's right and up axes in model space.
    const right = [m[0], m[4], m[8]];
    const up = [m[1], m[5], m[9]];
    for (let i = 0; i < 3; i++) cam.target[i] += (-dx * right[i] + dy * up[i]) * perPixel;
    this.redraw();
  }

  #orbit(dx, dy) {
    const cam = this.camera;
    cam.yaw -= dx * 0.008;
    cam.pitch = Math.max(-1.55, Math.min(1.55, cam.pitch + dy * 0.008));
    this.redraw();
  }

  #zoom(factor) {
    const cam = this.camera;
    cam.distance = Math.max(cam.radius * 0.05, Math.min(cam.radius * 50, cam.distance * factor));
    this.redraw();
  }

  #listen() {
    const canvas = this.canvas;
    const pointers = new Map();
    let pinch = null;
    canvas.addEventListener('contextmenu', (e) => e.preventDefault());
    canvas.addEventListener('pointerdown', (e) => {
      canvas.setPointerCapture(e.pointerId);
      pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, pan: e.button !== 0 || e.shiftKey });
      pinch = null;
    });
    const up = (e) => {
      pointers.delete(e.pointerId);
      pinch = null;
    };
    canvas.addEventListener('pointerup', up);
    canvas.addEventListener('pointercancel', up);
    canvas.addEventListener('pointermove', (e) => {
      const p = pointers.get(e.pointerId);
      if (!p) return;
      const dx = e.clientX - p.x;
      const dy = e.clientY - p.y;
      p.x = e.clientX;
      p.y = e.clientY;
      if (pointers.size === 1) {
        if (p.pan) this.#pan(dx, dy);
        else this.#orbit(dx, dy);
      } else if (pointers.size === 2) {
        const [a, b] = [...pointers.values()];
        const now = { d: Math.hypot(a.x - b.x, a.y - b.y), x: (a.x + b.x) / 2, y: (a.y + b.y) / 2 };
        if (pinch) {
          if (now.d > 0) this.#zoom(pinch.d / now.d);
          this.#pan(now.x - pinch.x, now.y - pinch.y);
        }
        pinch = now;
      }
    });
    canvas.addEventListener(
      'wheel',
      (e) => {
        e.preventDefault();
        this.#zoom(Math.exp(e.deltaY * (e.deltaMode === 1 ? 0.05 : 0.0015)));
      },
      { passive: false },
    );
    canvas.addEventListener('keydown', (e) => {
      const step = 24;
      const moves = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] };
      if (moves[e.key]) {
        const [dx, dy] = moves[e.key];
        if (e.shiftKey) this.#pan(dx, dy);
        else this.#orbit(dx, dy);
      } else if (e.key === '+' || e.key === '=') this.#zoom(1 / 1.15);
      else if (e.key === '-' || e.key === '_') this.#zoom(1.15);
      else if (e.key === '0') this.frameMesh();
      else return;
      e.preventDefault();
    });
  }
}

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

/** Unnormalized face normal of triangle f (twice its area vector). */
function faceNormal(positions, triangles, f, out) {
  const a = 3 * triangles[3 * f];
  const b = 3 * triangles[3 * f + 1];
  const c = 3 * triangles[3 * f + 2];
  const ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1], uz = positions[b + 2] - positions[a + 2];
  const vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1], vz = positions[c + 2] - positions[a + 2];
  out[0] = uy * vz - uz * vy;
  out[1] = uz * vx - ux * vz;
  out[2] = ux * vy - uy * vx;
  return out;
}

function flatNormals(positions, triangles) {
  const out = new Float32Array(triangles.length * 3);
  const n = [0, 0, 0];
  for (let f = 0; f < triangles.length / 3; f++) {
    faceNormal(positions, triangles, f, n);
    for (let k = 0; k < 3; k++) out.set(n, 9 * f + 3 * k);
  }
  return out;
}

/** Area-weighted vertex normals, per corner (the shader normalizes). */
function smoothNormals(positions, triangles) {
  const vertex = new Float32Array(positions.length);
  const n = [0, 0, 0];
  for (let f = 0; f < triangles.length / 3; f++) {
    faceNormal(positions, triangles, f, n);
    for (let k = 0; k < 3; k++) {
      const v = 3 * triangles[3 * f + k];
      vertex[v] += n[0];
      vertex[v + 1] += n[1];
      vertex[v + 2] += n[2];
    }
  }
  return unweld(vertex, triangles);
}

/**
 * Per corner, its triangle's mask: bit k set when the edge opposite corner k
 * is a feature edge, bits 3–5 (wireframe) all set.
 */
function triangleFlags(vertexCount, triangles, featureEdges) {
  const key = (a, b) => (a < b ? a * vertexCount + b : b * vertexCount + a);
  const features = new Set();
  for (let i = 0; i < featureEdges.length; i += 2) features.add(key(featureEdges[i], featureEdges[i + 1]));
  const out = new Uint32Array(triangles.length);
  for (let f = 0; f < triangles.length / 3; f++) {
    const t = [triangles[3 * f], triangles[3 * f + 1], triangles[3 * f + 2]];
    let mask = 0b111000;
    for (let k = 0; k < 3; k++) {
      if (features.has(key(t[(k + 1) % 3], t[(k + 2) % 3]))) mask |= 1 << k;
    }
    out[3 * f] = out[3 * f + 1] = out[3 * f + 2] = mask;
  }
  return out;
}

function bounds(positions) {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      lo[k] = Math.min(lo[k], positions[i + k]);
      hi[k] = Math.max(hi[k], positions[i + k]);
    }
  }
  if (!(lo[0] <= hi[0])) return { center: [0, 0, 0], radius: 1 };
  const center = lo.map((l, k) => (l + hi[k]) / 2);
  const radius = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2 || 1;
  return { center, radius };
}

// ---- WebGL helpers ----------------------------------------------------------

function buffer(gl, data) {
  const b = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, b);
  gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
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
    uniform(name) {
      if (!uniforms.has(name)) uniforms.set(name, gl.getUniformLocation(p, name));
      return uniforms.get(name);
    },
  };
}

// ---- 4×4 matrices, column-major ---------------------------------------------

function perspective(fovY, aspect, near, far) {
  const f = 1 / Math.tan(fovY / 2);
  const m = new Float32Array(16);
  m[0] = f / aspect;
  m[5] = f;
  m[10] = (far + near) / (near - far);
  m[11] = -1;
  m[14] = (2 * far * near) / (near - far);
  return m;
}

function translation(x, y, z) {
  const m = identity();
  m[12] = x;
  m[13] = y;
  m[14] = z;
  return m;
}

function rotationX(a) {
  const m = identity();
  const c = Math.cos(a), s = Math.sin(a);
  m[5] = c;
  m[6] = s;
  m[9] = -s;
  m[10] = c;
  return m;
}

function rotationY(a) {
  const m = identity();
  const c = Math.cos(a), s = Math.sin(a);
  m[0] = c;
  m[2] = -s;
  m[8] = s;
  m[10] = c;
  return m;
}

function identity() {
  const m = new Float32Array(16);
  m[0] = m[5] = m[10] = m[15] = 1;
  return m;
}

function multiply(a, b) {
  const m = new Float32Array(16);
  for (let col = 0; col < 4; col++) {
    for (let row = 0; row < 4; row++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + row] * b[col * 4 + k];
      m[col * 4 + row] = s;
    }
  }
  return m;
}
