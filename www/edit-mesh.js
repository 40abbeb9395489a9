// Geometry of the page's edit tools over the input mesh (the mesh as loaded,
// whose vertex ids the `features` option names): ray picking, shortest edge
// paths and feature curves. Pure functions and one class over typed arrays;
// it runs in the edit worker (edit-worker.js), never on the page's thread.

import { invert, multiply, transformPoint } from './matrix.js';

/**
 * The input mesh with what the tools need: vertex adjacency (CSR) for
 * shortest paths and the mean edge length for tolerances. Picking tests
 * every triangle (Möller–Trumbore, precomputed edge vectors): about 1 ms
 * for 15k triangles, in a worker.
 */
export class EditMesh {
  /**
   * @param {Float32Array} positions 3 per vertex
   * @param {Uint32Array} triangles 3 per face
   */
  constructor(positions, triangles) {
    this.positions = positions;
    this.triangles = triangles;
    const n = positions.length / 3;
    this.vertexCount = n;
    const faces = triangles.length / 3;
    // Edge vectors per face, in float64: e1 = b − a, e2 = c − a, and a.
    const geo = new Float64Array(faces * 9);
    for (let f = 0; f < faces; f++) {
      const a = 3 * triangles[3 * f];
      const b = 3 * triangles[3 * f + 1];
      const c = 3 * triangles[3 * f + 2];
      for (let k = 0; k < 3; k++) {
        geo[9 * f + k] = positions[a + k];
        geo[9 * f + 3 + k] = positions[b + k] - positions[a + k];
        geo[9 * f + 6 + k] = positions[c + k] - positions[a + k];
      }
    }
    this.geo = geo;
    // Undirected edges, each once: the adjacency as CSR.
    const key = (a, b) => (a < b ? a * n + b : b * n + a);
    const seen = new Set();
    const pairs = [];
    for (let f = 0; f < faces; f++) {
      for (let k = 0; k < 3; k++) {
        const a = triangles[3 * f + k];
        const b = triangles[3 * f + ((k + 1) % 3)];
        const id = key(a, b);
        if (!seen.has(id)) {
          seen.add(id);
          pairs.push(a, b);
        }
      }
    }
    const degree = new Uint32Array(n + 1);
    for (const v of pairs) degree[v + 1] += 1;
    for (let v = 0; v < n; v++) degree[v + 1] += degree[v];
    const offsets = degree;
    const fill = offsets.slice(0, n);
    const neighbors = new Uint32Array(pairs.length);
    let total = 0;
    for (let i = 0; i < pairs.length; i += 2) {
      const a = pairs[i];
      const b = pairs[i + 1];
      neighbors[fill[a]++] = b;
      neighbors[fill[b]++] = a;
      total += this.distance(a, b);
    }
    this.offsets = offsets;
    this.neighbors = neighbors;
    this.meanEdge = pairs.length ? total / (pairs.length / 2) : 1;
  }

  /** Euclidean distance between vertices a and b. */
  distance(a, b) {
    const p = this.positions;
    return Math.hypot(p[3 * a] - p[3 * b], p[3 * a + 1] - p[3 * b + 1], p[3 * a + 2] - p[3 * b + 2]);
  }

  /** Vertex v's position as [x, y, z]. */
  position(v) {
    const p = this.positions;
    return [p[3 * v], p[3 * v + 1], p[3 * v + 2]];
  }

  /**
   * The nearest triangle the ray origin + t·dir (t > 0) hits, or null:
   * { face, t, point: [x, y, z], vertex: the hit face's corner nearest the point }.
   */
  pick(origin, dir) {
    const g = this.geo;
    const faces = this.triangles.length / 3;
    const [ox, oy, oz] = origin;
    const [dx, dy, dz] = dir;
    let best = Infinity;
    let bestFace = -1;
    for (let f = 0; f < faces; f++) {
      const i = 9 * f;
      const e1x = g[i + 3], e1y = g[i + 4], e1z = g[i + 5];
      const e2x = g[i + 6], e2y = g[i + 7], e2z = g[i + 8];
      // p = dir × e2
      const px = dy * e2z - dz * e2y, py = dz * e2x - dx * e2z, pz = dx * e2y - dy * e2x;
      const det = e1x * px + e1y * py + e1z * pz;
      if (Math.abs(det) < 1e-300) continue;
      const inv = 1 / det;
      const tx = ox - g[i], ty = oy - g[i + 1], tz = oz - g[i + 2];
      const u = (tx * px + ty * py + tz * pz) * inv;
      if (u < 0 || u > 1) continue;
      const qx = ty * e1z - tz * e1y, qy = tz * e1x - tx * e1z, qz = tx * e1y - ty * e1x;
      const v = (dx * qx + dy * qy + dz * qz) * inv;
      if (v < 0 || u + v > 1) continue;
      const t = (e2x * qx + e2y * qy + e2z * qz) * inv;
      if (t > 0 && t < best) {
        best = t;
        bestFace = f;
      }
    }
    if (bestFace < 0) return null;
    const point = [ox + best * dx, oy + best * dy, oz + best * dz];
    let vertex = -1;
    let near = Infinity;
    for (let k = 0; k < 3; k++) {
      const c = this.triangles[3 * bestFace + k];
      const p = this.position(c);
      const d = Math.hypot(p[0] - point[0], p[1] - point[1], p[2] - point[2]);
      if (d < near) {
        near = d;
        vertex = c;
      }
    }
    return { face: bestFace, t: best, point, vertex };
  }

  /** The shortest edge path from vertex a to vertex b (Dijkstra), as vertex ids a … b; [a] when a = b, null when b is unreachable. */
  shortestPath(a, b) {
    if (a === b) return [a];
    const n = this.vertexCount;
    const dist = new Float64Array(n).fill(Infinity);
    const prev = new Int32Array(n).fill(-1);
    const done = new Uint8Array(n);
    const heap = new MinHeap();
    dist[a] = 0;
    heap.push(0, a);
    while (heap.size) {
      const [d, v] = heap.pop();
      if (done[v]) continue;
      done[v] = 1;
      if (v === b) break;
      for (let k = this.offsets[v]; k < this.offsets[v + 1]; k++) {
        const w = this.neighbors[k];
        const nd = d + this.distance(v, w);
        if (nd < dist[w]) {
          dist[w] = nd;
          prev[w] = v;
          heap.push(nd, w);
        }
      }
    }
    if (!done[b]) return null;
    const path = [b];
    for (let v = b; v !== a; v = prev[v]) path.push(prev[v]);
    return path.reverse();
  }

  /**
   * The feature curve nearest `point` among `edges` (vertex pairs), if one
   * passes within `tolerance`: the edges of the chain through it, which
   * stops at vertices where other than two feature edges meet. Returns a
   * flat array of vertex pairs, or null.
   */
  curveNear(point, edges, tolerance) {
    let best = tolerance;
    let bestEdge = -1;
    for (let i = 0; i < edges.length; i += 2) {
      const d = segmentDistance(point, this.position(edges[i]), this.position(edges[i + 1]));
      if (d <= best) {
        best = d;
        bestEdge = i;
      }
    }
    if (bestEdge < 0) return null;
    const incident = new Map(); // vertex → edge offsets
    for (let i = 0; i < edges.length; i += 2) {
      for (const v of [edges[i], edges[i + 1]]) {
        if (!incident.has(v)) incident.set(v, []);
        incident.get(v).push(i);
      }
    }
    const taken = new Set([bestEdge]);
    const stack = [edges[bestEdge], edges[bestEdge + 1]];
    while (stack.length) {
      const v = stack.pop();
      const around = incident.get(v);
      if (around.length !== 2) continue; // a corner, a branch or an end
      for (const i of around) {
        if (taken.has(i)) continue;
        taken.add(i);
        stack.push(edges[i] === v ? edges[i + 1] : edges[i]);
      }
    }
    const out = [];
    for (const i of [...taken].sort((x, y) => x - y)) out.push(edges[i], edges[i + 1]);
    return out;
  }
}

/** Distance from point p to the segment a–b. */
export function segmentDistance(p, a, b) {
  const ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
  const ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
  const len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
  const t = len2 > 0 ? Math.max(0, Math.min(1, (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len2)) : 0;
  return Math.hypot(ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]);
}

/**
 * The ray under CSS pixel (x, y) of a view of `width` × `height` CSS pixels
 * drawn with `modelView` and `proj` (column-major 4×4, as the viewer reports
 * them): { origin, dir } in model space, dir of unit length, and
 * `worldPerPixel(point)`, the model length one CSS pixel spans at a point.
 */
export function pixelRay({ modelView, proj, width, height }, x, y) {
  const inverse = invert(multiply(proj, modelView, Float64Array));
  const ndcX = (2 * x) / width - 1;
  const ndcY = 1 - (2 * y) / height;
  const near = transformPoint(inverse, [ndcX, ndcY, -1]);
  const far = transformPoint(inverse, [ndcX, ndcY, 1]);
  const d = [far[0] - near[0], far[1] - near[1], far[2] - near[2]];
  const len = Math.hypot(...d) || 1;
  const worldPerPixel = (p) => {
    // Depth of p in front of the camera, and the view height at that depth.
    const depth = -(modelView[2] * p[0] + modelView[6] * p[1] + modelView[10] * p[2] + modelView[14]);
    return (2 * Math.max(depth, 0)) / (proj[5] * height);
  };
  return { origin: near, dir: d.map((c) => c / len), worldPerPixel };
}

/** A binary min-heap of (key, value) pairs. */
class MinHeap {
  constructor() {
    this.keys = [];
    this.values = [];
  }

  get size() {
    return this.keys.length;
  }

  push(key, value) {
    const { keys, values } = this;
    let i = keys.length;
    keys.push(key);
    values.push(value);
    while (i > 0) {
      const parent = (i - 1) >> 1;
      if (keys[parent] <= key) break;
      keys[i] = keys[parent];
      values[i] = values[parent];
      i = parent;
    }
    keys[i] = key;
    values[i] = value;
  }

  pop() {
    const { keys, values } = this;
    const top = [keys[0], values[0]];
    const lastKey = keys.pop();
    const lastValue = values.pop();
    if (keys.length) {
      let i = 0;
      for (;;) {
        let child = 2 * i + 1;
        if (child >= keys.length) break;
        if (child + 1 < keys.length && keys[child + 1] < keys[child]) child += 1;
        if (keys[child] >= lastKey) break;
        keys[i] = keys[child];
        values[i] = values[child];
        i = child;
      }
      keys[i] = lastKey;
      values[i] = lastValue;
    }
    return top;
  }
}
