// The scene of every stage, built from the pipeline's typed arrays for a
// Viewer (see viewer.js for what a scene is). Runs where the viewers are: in
// the render worker (render-worker.js), or on the page without one.
//
// `data` is what the pipeline has sent so far: `mesh`, the loaded input
// ({ positions, triangles, featureEdges, corners }), and once the method has
// finished `result`, the worker's result message ({ arrays, patchCount,
// conformalRange }).

import { COLOR, edgeFlags, triangulateQuads } from './viewer.js';

/** At most this many cross glyphs are drawn (every k-th face beyond). */
const MAX_GLYPHS = 6000;

/** Point colours, also used by the page's legends. */
export const POINT_COLORS = {
  corner: [1.0, 0.86, 0.25],
  valence3: [0.3, 0.55, 1.0],
  valence5: [0.95, 0.25, 0.25],
  other: [0.75, 0.35, 0.95],
};
const rgb = POINT_COLORS;


/** Points at vertex ids of `positions`, coloured by `color(i)`. */
function vertexPoints(v, positions, ids, color, size) {
  const p = new Float32Array(ids.length * 3);
  const c = new Float32Array(ids.length * 3);
  ids.forEach((id, i) => {
    p.set(positions.subarray(3 * id, 3 * id + 3), 3 * i);
    c.set(color(i), 3 * i);
  });
  return v.createPoints(p, c, size);
}

const byQuarterIndex = (indices) => (i) => (indices[i] === 1 ? rgb.valence3 : indices[i] === -1 ? rgb.valence5 : rgb.other);
const byValence = (valences) => (i) => (valences[i] === 3 ? rgb.valence3 : valences[i] === 5 ? rgb.valence5 : rgb.other);

/** Per triangle corner, (value of its vertex, 0), for a heat map. */
function cornerScalars(triangles, values, map) {
  const aux = new Float32Array(triangles.length * 2);
  for (let c = 0; c < triangles.length; c++) aux[2 * c] = map(values[triangles[c]]);
  return aux;
}

/** The stage mesh (the remeshed components) from the result, or the input mesh before it. */
function stageMesh(a) {
  return { positions: a.inputPositions, triangles: a.inputTriangles, featureEdges: a.featureEdges, corners: a.corners };
}

/** The output quad mesh (quads and any other polygons) as triangles with wire/highlight bits. */
function quadSurface(a) {
  const { triangles: quadTriangles, wire: quadWire } = triangulateQuads(a.quads);
  // Non-quad faces (only without strict validation) as fans, edges highlighted.
  const fans = [];
  const fanWire = [];
  const polyEdges = [];
  for (let k = 0; k + 1 < a.polygonOffsets.length; k++) {
    const face = a.polygons.subarray(a.polygonOffsets[k], a.polygonOffsets[k + 1]);
    for (let i = 0; i < face.length; i++) polyEdges.push(face[i], face[(i + 1) % face.length]);
    for (let i = 1; i + 1 < face.length; i++) {
      fans.push(face[0], face[i], face[i + 1]);
      // Edge opposite corner 0 is always a polygon edge; the first/last fan triangle also own a side.
      fanWire.push(8 | (i === 1 ? 32 : 0) | (i + 2 === face.length ? 16 : 0));
    }
  }
  const triangles = new Uint32Array(quadTriangles.length + fans.length);
  triangles.set(quadTriangles);
  triangles.set(fans, quadTriangles.length);
  const wire = new Uint32Array(quadWire.length + fanWire.length);
  wire.set(quadWire);
  wire.set(fanWire, quadWire.length);
  return { positions: Float32Array.from(a.positions), triangles, wire, polyEdges, quadTriangleCount: quadTriangles.length / 3 };
}

/**
 * Builds the 3D scene of `stage`, or null when its data has not arrived.
 * `jacobian`: colour the quad mesh by its scaled Jacobian.
 */
export function buildScene(v, stage, { mesh, result }, { jacobian = false } = {}) {
  const a = result?.arrays;
  // 'original': stage 1 as read from the file, before the re-tessellation.
  if (stage === 'input' || stage === 'original') {
    const m = a && stage === 'input' ? stageMesh(a) : mesh;
    if (!m) return null;
    const flags = edgeFlags(m.positions.length / 3, m.triangles, m.featureEdges);
    return {
      surface: v.createSurface({ positions: m.positions, triangles: m.triangles, flags }),
      points: [vertexPoints(v, m.positions, m.corners, () => rgb.corner, 7)],
    };
  }
  if (!a) return null;
  const m = stageMesh(a);
  const vertexCount = m.positions.length / 3;
  const featureFlags = () => edgeFlags(vertexCount, m.triangles, m.featureEdges);
  const cones = () => vertexPoints(v, m.positions, a.singularities, byQuarterIndex(a.singularityIndices), 9);
  switch (stage) {
    case 'field': {
      const faces = m.triangles.length / 3;
      const every = Math.max(1, Math.ceil(faces / MAX_GLYPHS));
      const glyphs = every === 1 ? a.crossGlyphs : decimate(a.crossGlyphs, 12, every);
      return {
        surface: v.createSurface({ positions: m.positions, triangles: m.triangles, flags: featureFlags() }),
        lines: [v.createLines(glyphs, [0.12, 0.2, 0.45])],
        points: [cones()],
      };
    }
    case 'ricci': {
      const range = result.conformalRange;
      const aux = cornerScalars(m.triangles, a.conformalFactor, (u) => 0.5 + 0.5 * Math.max(-1, Math.min(1, u / range)));
      return {
        surface: v.createSurface({ positions: m.positions, triangles: m.triangles, aux, colorMode: COLOR.heat, flags: edgeFlags(vertexCount, m.triangles, [], 0) }),
        points: [cones()],
      };
    }
    case 'cut':
      return {
        surface: v.createSurface({ positions: m.positions, triangles: m.triangles, flags: edgeFlags(vertexCount, m.triangles, a.cutEdges), highlightColor: [0.9, 0.15, 0.2] }),
        points: [cones()],
      };
    case 'param':
      return {
        surface: v.createSurface({ positions: m.positions, triangles: m.triangles, aux: a.uv, colorMode: COLOR.checker, flags: featureFlags(), highlightColor: [0.1, 0.45, 0.9] }),
        points: [cones()],
      };
    case 'motorcycle': {
      const q = quadSurface(a);
      const aux = new Float32Array(q.triangles.length * 2);
      for (let t = 0; t < q.quadTriangleCount; t++) {
        const patch = a.quadPatch[(t / 2) | 0] ?? 0;
        for (let k = 0; k < 3; k++) aux[6 * t + 2 * k] = patch;
      }
      return {
        surface: v.createSurface({ positions: q.positions, triangles: q.triangles, aux, colorMode: COLOR.palette, flags: edgeFlags(q.positions.length / 3, q.triangles, a.motorcycleEdges, 0), highlightColor: [0.08, 0.08, 0.1] }),
        points: [vertexPoints(v, q.positions, a.quadIrregular, byValence(a.quadIrregularValence), 8)],
      };
    }
    case 'quad': {
      const q = quadSurface(a);
      let aux;
      if (jacobian) {
        aux = new Float32Array(q.triangles.length * 2);
        for (let t = 0; t < q.quadTriangleCount; t++) {
          // Scaled Jacobian in [0.2, 1] mapped to red → green; below 0.2 is red.
          const j = (a.quadScaledJacobian[(t / 2) | 0] - 0.2) / 0.8;
          for (let k = 0; k < 3; k++) aux[6 * t + 2 * k] = Math.max(0, Math.min(1, j));
        }
      }
      return {
        surface: v.createSurface({ positions: q.positions, triangles: q.triangles, flags: edgeFlags(q.positions.length / 3, q.triangles, q.polyEdges, q.wire), aux, colorMode: jacobian ? COLOR.quality : COLOR.plain, highlightColor: [0.95, 0.2, 0.2] }),
        points: [vertexPoints(v, q.positions, a.quadIrregular, byValence(a.quadIrregularValence), 8)],
        wireframe: true,
      };
    }
    default:
      return null;
  }
}

/** Every `every`-th record of `stride` floats. */
function decimate(array, stride, every) {
  const n = Math.floor(array.length / stride / every);
  const out = new Float32Array(n * stride);
  for (let i = 0; i < n; i++) out.set(array.subarray(i * every * stride, (i * every + 1) * stride), i * stride);
  return out;
}

/** The 2D scene of `stage` (flat disk, uv domain), or null. */
export function buildFlatScene(v, stage, { result }) {
  const a = result?.arrays;
  if (!a) return null;
  if (stage === 'cut') {
    const lp = a.layoutPositions;
    const positions = new Float32Array((lp.length / 2) * 3);
    for (let i = 0; i < lp.length / 2; i++) positions.set([lp[2 * i], lp[2 * i + 1], 0], 3 * i);
    // The disk's boundary (the cut, opened up) highlighted.
    const boundary = boundaryEdges(a.layoutTriangles);
    const range = result.conformalRange;
    // u of the original vertex of each corner.
    const aux = new Float32Array(a.layoutTriangles.length * 2);
    for (let c = 0; c < a.inputTriangles.length; c++) aux[2 * c] = 0.5 + 0.5 * Math.max(-1, Math.min(1, a.conformalFactor[a.inputTriangles[c]] / range));
    return {
      surface: v.createSurface({ positions, triangles: a.layoutTriangles, aux, colorMode: COLOR.heat, flags: edgeFlags(positions.length / 3, a.layoutTriangles, boundary), highlightColor: [0.9, 0.15, 0.2] }),
      wireframe: true,
    };
  }
  if (stage === 'param') {
    const corners = a.uv.length / 2;
    const positions = new Float32Array(corners * 3);
    for (let c = 0; c < corners; c++) positions.set([a.uv[2 * c], a.uv[2 * c + 1], 0], 3 * c);
    const triangles = new Uint32Array(corners).map((_, i) => i);
    const seg = a.uvFeatureSegments;
    const lines = new Float32Array((seg.length / 4) * 6);
    for (let s = 0; s < seg.length / 4; s++) lines.set([seg[4 * s], seg[4 * s + 1], 0, seg[4 * s + 2], seg[4 * s + 3], 0], 6 * s);
    return {
      surface: v.createSurface({ positions, triangles, aux: a.uv, colorMode: COLOR.checker, flags: new Uint32Array(corners / 3) }),
      lines: [v.createLines(lines, [0.1, 0.45, 0.9])],
    };
  }
  return null;
}

/** Edges (vertex pairs) with one triangle. */
function boundaryEdges(triangles) {
  const count = new Map();
  for (let f = 0; f < triangles.length / 3; f++) {
    for (let k = 0; k < 3; k++) {
      const a = triangles[3 * f + k];
      const b = triangles[3 * f + ((k + 1) % 3)];
      const key = a < b ? `${a},${b}` : `${b},${a}`;
      count.set(key, (count.get(key) ?? 0) + 1);
    }
  }
  const out = [];
  for (const [key, n] of count) if (n === 1) out.push(...key.split(',').map(Number));
  return out;
}
