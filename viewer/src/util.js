// Small pure helpers of the viewer (no DOM, no WebGL).

import * as THREE from "three";

/// base64 → Uint8Array (its own buffer, so typed views of it are aligned).
export function decodeBase64(s) {
  const bin = atob(s);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
  return out;
}

/// The planning step in effect at `frame`: the last one whose frame is <= frame (null before the first).
export function stepAt(steps, frame) {
  let best = null;
  for (const s of steps) if (s.frame <= frame) best = s;
  return best;
}

/// The budget snapshot in effect at `frame` (0-based): the largest budget B with B <= frame + 1,
/// else the first one (the map before its first snapshot is not stored; the page says so).
export function budgetAt(budgets, frame) {
  let best = null;
  for (const b of budgets) if (b.budget <= frame + 1) best = b;
  return best || budgets[0] || null;
}

/// An OpenCV camera (x right, y down, z forward) quaternion [x, y, z, w] → three.js camera
/// orientation (x right, y up, looking down −z).
export function openCvToThree(q) {
  const r = new THREE.Quaternion(q[0], q[1], q[2], q[3]);
  return r.multiply(new THREE.Quaternion(1, 0, 0, 0));  // rotation by π about x
}

/// Line segments (flat xyz pairs) of a camera frustum at `depth` metres: apex to the four image
/// corners and the image rectangle, for pose p, q (OpenCV convention) and camera {width, height, hfov_deg}.
export function frustumSegments(p, q, cam, depth) {
  const R = new THREE.Matrix4().makeRotationFromQuaternion(new THREE.Quaternion(q[0], q[1], q[2], q[3]));
  const tx = Math.tan((cam.hfov_deg * Math.PI) / 360);
  const ty = (tx * cam.height) / cam.width;
  const o = new THREE.Vector3(...p);
  const corner = (sx, sy) => new THREE.Vector3(sx * tx * depth, sy * ty * depth, depth).applyMatrix4(R).add(o);
  const c = [corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)];
  const out = [];
  const seg = (a, b) => out.push(a.x, a.y, a.z, b.x, b.y, b.z);
  for (let i = 0; i < 4; ++i) { seg(o, c[i]); seg(c[i], c[(i + 1) % 4]); }
  // The image's top edge marked by a small tick (which way is up).
  const top = c[0].clone().add(c[1]).multiplyScalar(0.5);
  seg(top, top.clone().add(c[0].clone().sub(c[3]).multiplyScalar(0.25)));
  return out;
}

/// A colour ramp for IG_geo normalised to [0, 1]: dark violet (low) → teal → yellow (high).
export function igColor(t) {
  const stops = [[0.27, 0.0, 0.33], [0.13, 0.57, 0.55], [0.99, 0.91, 0.14]];
  const x = Math.max(0, Math.min(1, t)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(x)), f = x - i;
  return stops[i].map((v, k) => v + f * (stops[i + 1][k] - v));
}

/// A distinct colour per object index (golden-angle hues).
export function objectColor(k) {
  return new THREE.Color().setHSL(((k * 0.618034) % 1 + 1) % 1, 0.75, 0.6);
}
