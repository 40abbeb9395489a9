// The edit tools' thread: picks, shortest paths and feature curves on the
// input mesh (edit-mesh.js), so that a large mesh never stalls the page
// while the pipeline worker is busy re-solving.
//
// Protocol, page → worker:
//   { type: 'mesh', positions, triangles }   the input mesh as loaded (vertex ids = the `features` option's)
//   { type: 'features', edges }              the current feature edges (vertex pairs), for erasing
//   { type: 'begin', tool, x, y, camera }    a press on the 3D view; tool 'feature' | 'erase' | 'stroke';
//                                            (x, y) in CSS pixels, camera = the viewer's { modelView, proj, width, height }
//   { type: 'extend', x, y, camera }         the pointer moved while pressed
//   { type: 'end', x, y, camera, dragged }   released; dragged: it moved more than a few pixels
//   { type: 'cancel' }                       drop the gesture and the pending first vertex
// worker → page (one reply per begin, extend and end):
//   { type: 'preview', points, anchor }      what to draw while the gesture goes on: a polyline
//                                            (flat xyz, Float32Array) and a marked vertex position or null
//   { type: 'commit', tool, edges | stroke } the finished edit: edges (vertex pairs) to add or erase,
//                                            or a stroke (flat xyz, Float64Array)
//   { type: 'none', message }                the gesture ended without an edit; message says why

import { EditMesh, pixelRay } from './edit-mesh.js';

/** A feature curve within this many CSS pixels of the press is erased. */
const ERASE_PIXELS = 12;

let mesh = null;
let features = new Uint32Array(0);
let gesture = null;
let anchor = -1; // the add-feature tool's first clicked vertex

self.onmessage = ({ data }) => {
  switch (data.type) {
    case 'mesh':
      mesh = new EditMesh(data.positions, data.triangles);
      gesture = null;
      anchor = -1;
      break;
    case 'features':
      features = data.edges;
      break;
    case 'cancel':
      gesture = null;
      anchor = -1;
      self.postMessage({ type: 'preview', points: new Float32Array(0), anchor: null });
      break;
    case 'begin':
      begin(data);
      break;
    case 'extend':
      if (gesture) extend(data);
      break;
    case 'end':
      end(data);
      break;
  }
};

function hit({ x, y, camera }) {
  if (!mesh || !camera) return null;
  const ray = pixelRay(camera, x, y);
  const picked = mesh.pick(ray.origin, ray.dir);
  return picked && { ...picked, worldPerPixel: ray.worldPerPixel(picked.point) };
}

function begin(message) {
  const h = hit(message);
  gesture = { tool: message.tool, path: [], points: [], erase: [], started: !!h };
  if (h) step(h);
  preview();
}

function extend(message) {
  const h = hit(message);
  if (h) step(h);
  preview();
}

/** Adds a picked point to the gesture. */
function step(h) {
  const g = gesture;
  if (g.tool === 'feature') {
    if (!g.path.length) g.path.push(h.vertex);
    const last = g.path[g.path.length - 1];
    if (h.vertex !== last) {
      const leg = mesh.shortestPath(last, h.vertex);
      if (leg) g.path.push(...leg.slice(1));
    }
  } else if (g.tool === 'stroke') {
    const p = g.points;
    const n = p.length;
    // Skip samples closer than a fifth of an edge to the previous one.
    if (!n || Math.hypot(p[n - 3] - h.point[0], p[n - 2] - h.point[1], p[n - 1] - h.point[2]) > 0.2 * mesh.meanEdge) p.push(...h.point);
  } else if (g.tool === 'erase') {
    const tolerance = Math.max(ERASE_PIXELS * h.worldPerPixel, 0.5 * mesh.meanEdge);
    const curve = mesh.curveNear(h.point, features, tolerance);
    if (curve) g.erase.push(...curve);
  }
}

function end(message) {
  const g = gesture;
  if (!g) return reply({ type: 'none', message: 'no gesture' });
  const h = hit(message);
  if (h && message.dragged) step(h);
  gesture = null;
  if (g.tool === 'stroke') {
    if (g.points.length < 6) return reply({ type: 'none', message: 'a stroke needs a drag across the surface' });
    return reply({ type: 'commit', tool: 'stroke', stroke: Float64Array.from(g.points) });
  }
  if (g.tool === 'erase') {
    if (!g.erase.length) return reply({ type: 'none', message: 'no feature curve there' });
    return reply({ type: 'commit', tool: 'erase', edges: Uint32Array.from(g.erase) });
  }
  // Add feature: a drag is a path; a click sets the first vertex or, with one set, ends the path there.
  let path = g.path;
  if (!message.dragged) {
    if (!path.length) return reply({ type: 'none', message: 'click on the surface' });
    const v = path[0];
    if (anchor < 0 || anchor === v) {
      anchor = v;
      return reply({ type: 'preview', points: new Float32Array(0), anchor: mesh.position(v) });
    }
    path = mesh.shortestPath(anchor, v) ?? [];
    anchor = -1;
  }
  anchor = message.dragged ? -1 : anchor;
  if (path.length < 2) return reply({ type: 'none', message: 'the path needs two different vertices (on one part of the mesh)' });
  const edges = new Uint32Array(2 * (path.length - 1));
  for (let i = 0; i + 1 < path.length; i++) edges.set([path[i], path[i + 1]], 2 * i);
  reply({ type: 'commit', tool: 'feature', edges });
}

function preview() {
  const g = gesture;
  let points = new Float32Array(0);
  if (g?.tool === 'feature') {
    points = new Float32Array(g.path.length * 3);
    g.path.forEach((v, i) => points.set(mesh.position(v), 3 * i));
  } else if (g?.tool === 'stroke') {
    points = Float32Array.from(g.points);
  } else if (g?.tool === 'erase') {
    points = Float32Array.from(g.erase.flatMap((v) => mesh.position(v)));
  }
  reply({ type: 'preview', points, segments: g?.tool === 'erase', anchor: anchor >= 0 ? mesh.position(anchor) : null });
}

function reply(message) {
  const transfer = [message.points, message.edges, message.stroke].filter(Boolean).map((a) => a.buffer);
  self.postMessage(message, transfer);
}
