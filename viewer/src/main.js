// The episode viewer (docs/viewer.md). Draws what `occamview view` prepared in
// window.OCCAMVIEW_VIEWER (data/viewer_data.js): one pane per run with a shared camera, a timeline
// over frames with the planning steps as ticks, and a side panel with each step's numbers. The 3DGS
// map of each budget is loaded on demand from data/map<run>_f<B>.js. window.occamview is the page's
// small API for scripts and the browser test.

import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { SparkRenderer, SplatMesh } from "@sparkjsdev/spark";
import { decodeBase64, frustumSegments, igColor, objectColor, openCvToThree, stepAt, budgetAt } from "./util.js";
import { buildDom, renderPanel, renderPlot, renderTicks } from "./ui.js";

const data = window.OCCAMVIEW_VIEWER;
const api = { ready: false, error: null };
window.occamview = api;

const layers = { splats: true, mesh: false, trajectory: true, candidates: true, boxes: true, proxies: true, coverage: false };
const state = { frame: 0, follow: false, playing: false };
let renderPending = false;

function fail(e) {
  api.error = String(e && e.stack ? e.stack : e);
  console.error("viewer:", e);
  const el = document.getElementById("status");
  if (el) el.textContent = "error: " + e;
}

function loadScript(src) {
  return new Promise((resolve, reject) => {
    const s = document.createElement("script");
    s.src = src;
    s.onload = resolve;
    s.onerror = () => reject(new Error("cannot load " + src));
    document.head.appendChild(s);
  });
}

// ---- scene content shared by the panes of one GT scene -------------------------------------
function sceneObjects(sc) {
  const out = {};
  if (sc.mesh) {
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.BufferAttribute(new Float32Array(decodeBase64(sc.mesh.positions).buffer), 3));
    g.setAttribute("color", new THREE.BufferAttribute(decodeBase64(sc.mesh.colors), 3, true));
    g.setIndex(new THREE.BufferAttribute(new Uint32Array(decodeBase64(sc.mesh.indices).buffer), 1));
    g.computeVertexNormals();
    out.mesh = g;
  }
  if (sc.gt_points) {
    const q = new Uint16Array(decodeBase64(sc.gt_points.positions).buffer);
    const p = new Float32Array(q.length);
    for (let i = 0; i < q.length; ++i) p[i] = sc.gt_points.origin[i % 3] + q[i] * sc.gt_points.step[i % 3];
    out.gtPositions = p;
    out.observable = decodeBase64(sc.gt_points.observable);
  }
  return out;
}

// ---- one pane per run ------------------------------------------------------------------------
class Pane {
  constructor(index, run, shared, camera, container) {
    this.index = index;
    this.run = run;
    this.camera = camera;
    this.canvas = document.createElement("canvas");
    this.canvas.className = "pane-canvas";
    this.canvas.dataset.run = String(index);
    container.appendChild(this.canvas);
    this.renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias: false, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0x202226);
    this.scene = new THREE.Scene();
    this.spark = new SparkRenderer({ renderer: this.renderer, onDirty: requestRender });
    this.scene.add(this.spark);
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.7));
    const sun = new THREE.DirectionalLight(0xffffff, 0.8);
    sun.position.set(1, 2, 3);
    this.scene.add(sun);
    this.splats = new Map();  // budget key -> SplatMesh
    this.shownSplat = null;
    this.groups = {};
    for (const name of ["trajectory", "candidates", "boxes", "proxies", "coverage"]) {
      this.groups[name] = new THREE.Group();
      this.scene.add(this.groups[name]);
    }
    if (shared.mesh) {
      const m = new THREE.Mesh(shared.mesh, new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide,
                                                                        transparent: true, opacity: 0.55 }));
      this.meshObject = m;
      this.scene.add(m);
    }
    if (shared.gtPositions) {
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.BufferAttribute(shared.gtPositions, 3));
      this.coverageColors = new THREE.BufferAttribute(new Uint8Array(shared.gtPositions.length), 3, true);
      g.setAttribute("color", this.coverageColors);
      this.coverage = new THREE.Points(g, new THREE.PointsMaterial({ size: 0.012, vertexColors: true }));
      this.observable = shared.observable;
      this.groups.coverage.add(this.coverage);
      this.coverageBudget = null;
    }
    const traj = run.trajectory;
    this.positions = new Float32Array((traj.length / 7) * 3);
    for (let i = 0; i < traj.length / 7; ++i) for (let a = 0; a < 3; ++a) this.positions[3 * i + a] = traj[7 * i + a];
    const tg = new THREE.BufferGeometry();
    tg.setAttribute("position", new THREE.BufferAttribute(this.positions, 3));
    this.trajLine = new THREE.Line(tg, new THREE.LineBasicMaterial({ color: 0xffffff }));
    this.groups.trajectory.add(this.trajLine);
    this.agent = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0xffffff }));
    this.groups.trajectory.add(this.agent);
    this.stepShown = null;
  }

  frames() { return this.run.trajectory.length / 7; }

  pose(frame) {
    const t = this.run.trajectory, i = 7 * Math.max(0, Math.min(frame, this.frames() - 1));
    return { p: [t[i], t[i + 1], t[i + 2]], q: [t[i + 3], t[i + 4], t[i + 5], t[i + 6]] };
  }

  async showBudget(frame) {
    const b = budgetAt(this.run.budgets, frame);
    const key = b && b.map_key;
    if (this.shownSplat) this.shownSplat.visible = false;
    this.shownSplat = null;
    if (!key) return;
    let mesh = this.splats.get(key);
    if (!mesh) {
      if (!(window.OCCAMVIEW_SPLATS && window.OCCAMVIEW_SPLATS[key])) await loadScript(b.map);
      const bytes = decodeBase64(window.OCCAMVIEW_SPLATS[key]);
      delete window.OCCAMVIEW_SPLATS[key];
      mesh = new SplatMesh({ fileBytes: bytes, fileType: "splat" });
      this.splats.set(key, mesh);
      this.scene.add(mesh);
      await mesh.initialized;
    }
    mesh.visible = layers.splats;
    this.shownSplat = mesh;
  }

  showCoverage(frame) {
    if (!this.coverage) return;
    const b = budgetAt(this.run.budgets, frame);
    const key = b ? b.budget : -1;
    if (key === this.coverageBudget) return;
    this.coverageBudget = key;
    const covered = b && b.covered ? decodeBase64(b.covered) : null;
    const c = this.coverageColors.array;
    for (let i = 0; i < c.length / 3; ++i) {
      const obs = (this.observable[i >> 3] >> (i & 7)) & 1;
      const cov = covered ? (covered[i >> 3] >> (i & 7)) & 1 : 0;
      const col = cov ? [40, 200, 90] : obs ? [230, 60, 50] : [90, 90, 90];
      c[3 * i] = col[0]; c[3 * i + 1] = col[1]; c[3 * i + 2] = col[2];
    }
    this.coverageColors.needsUpdate = true;
  }

  showStep(step) {
    if (step === this.stepShown) return;
    this.stepShown = step;
    this.proxiesShown = null;
    for (const name of ["candidates", "boxes", "proxies"]) {
      const g = this.groups[name];
      for (const c of [...g.children]) { g.remove(c); c.geometry?.dispose(); c.material?.map?.dispose(); c.material?.dispose(); }
    }
    if (!step || !step.candidates) return;
    const cam = this.run.camera;
    const n = step.candidates.length;
    let lo = Infinity, hi = -Infinity;
    for (const c of step.candidates) { lo = Math.min(lo, c.ig_geo); hi = Math.max(hi, c.ig_geo); }
    const floor = new Set(step.floor || []);
    const pos = [], col = [];
    for (let i = 0; i < n; ++i) {
      const c = step.candidates[i];
      const depth = floor.has(i) ? 0.28 : 0.16;
      const seg = frustumSegments(c.p, c.q, cam, depth);
      const rgb = igColor(hi > lo ? (c.ig_geo - lo) / (hi - lo) : 1);
      for (let k = 0; k < seg.length; k += 3) { pos.push(seg[k], seg[k + 1], seg[k + 2]); col.push(...rgb); }
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
    g.setAttribute("color", new THREE.Float32BufferAttribute(col, 3));
    this.groups.candidates.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ vertexColors: true })));
    // The floor set as white rings, the two choices as spheres: geometric blue, OccamView orange.
    for (const i of floor) {
      const ring = new THREE.Mesh(new THREE.SphereGeometry(0.05, 10, 6), new THREE.MeshBasicMaterial({ color: 0xffffff, wireframe: true }));
      ring.position.fromArray(step.candidates[i].p);
      this.groups.candidates.add(ring);
    }
    const mark = (i, color, r) => {
      const s = new THREE.Mesh(new THREE.SphereGeometry(r, 16, 10), new THREE.MeshBasicMaterial({ color }));
      s.position.fromArray(step.candidates[i].p);
      this.groups.candidates.add(s);
    };
    mark(step.geometric, 0x3f8cff, 0.07);
    mark(step.chosen, 0xff8c1a, step.chosen === step.geometric ? 0.045 : 0.07);
    // Object memory boxes with labels.
    (step.boxes || []).forEach((b, k) => {
      const box = new THREE.Box3(new THREE.Vector3(...b.extent_min), new THREE.Vector3(...b.extent_max));
      const color = objectColor(k);
      this.groups.boxes.add(new THREE.Box3Helper(box, color));
      this.groups.boxes.add(labelSprite(b.label, color, box));
    });
  }

  /// Proxy voxels of the step, coloured by their object, from the step's own script.
  async showProxies(step) {
    if (!step || !step.proxies || step === this.proxiesShown) return;
    const { file, key } = step.proxies;
    if (!(window.OCCAMVIEW_PROXIES && window.OCCAMVIEW_PROXIES[key])) await loadScript(file);
    if (step !== this.stepShown) return;  // the frame moved on while it loaded
    const px = window.OCCAMVIEW_PROXIES[key];
    const coords = new Uint16Array(decodeBase64(px.coords).buffer);
    const owner = new Uint16Array(decodeBase64(px.objects).buffer);
    const pos = new Float32Array(coords.length), col = new Float32Array(coords.length);
    for (let i = 0; i < owner.length; ++i) {
      for (let a = 0; a < 3; ++a) pos[3 * i + a] = px.origin[a] + (coords[3 * i + a] + 0.5) * px.voxel_size;
      const c = objectColor(owner[i]);
      col[3 * i] = c.r; col[3 * i + 1] = c.g; col[3 * i + 2] = c.b;
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.BufferAttribute(pos, 3));
    g.setAttribute("color", new THREE.BufferAttribute(col, 3));
    this.groups.proxies.add(new THREE.Points(g, new THREE.PointsMaterial({ size: px.voxel_size * 0.8, vertexColors: true,
                                                                         transparent: true, opacity: 0.6 })));
    this.proxiesShown = step;
  }

  async update(frame) {
    const f = Math.min(frame, this.frames() - 1);
    this.trajLine.geometry.setDrawRange(0, f + 1);
    const { p, q } = this.pose(f);
    const seg = frustumSegments(p, q, this.run.camera, 0.3);
    this.agent.geometry.setAttribute("position", new THREE.Float32BufferAttribute(seg, 3));
    const step = stepAt(this.run.steps, f);
    this.showStep(step);
    this.showCoverage(f);
    await Promise.all([this.showBudget(f), this.showProxies(step)]);
    this.applyLayers();
  }

  applyLayers() {
    for (const [name, g] of Object.entries(this.groups)) g.visible = layers[name];
    if (this.meshObject) this.meshObject.visible = layers.mesh;
    if (this.shownSplat) this.shownSplat.visible = layers.splats;
  }

  resize(w, h) {
    this.renderer.setSize(w, h, false);
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}

function labelSprite(text, color, box) {
  const c = document.createElement("canvas");
  const m = c.getContext("2d");
  m.font = "28px sans-serif";
  c.width = Math.ceil(m.measureText(text).width) + 16; c.height = 48;
  const g = c.getContext("2d");
  g.fillStyle = "rgba(0,0,0,0.6)";
  g.fillRect(0, 0, c.width, c.height);
  g.font = "28px sans-serif";
  g.fillStyle = "#" + color.getHexString();
  g.fillText(text, 8, 34);
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(c), depthTest: false }));
  const centre = box.getCenter(new THREE.Vector3());
  s.position.set(centre.x, centre.y, box.max.z + 0.08);
  s.scale.set(0.15 * (c.width / c.height), 0.15, 1);
  return s;
}

// ---- the page ---------------------------------------------------------------------------------
let panes = [];
let camera, controls, dom;

function requestRender() {
  if (renderPending) return;
  renderPending = true;
  requestAnimationFrame(() => {
    renderPending = false;
    for (const p of panes) p.render();
  });
}

function maxFrames() { return Math.max(...panes.map((p) => p.frames())); }

function followAgent() {
  const p = panes[0].pose(state.frame);
  const cam = panes[0].run.camera;
  camera.position.fromArray(p.p);
  camera.quaternion.copy(openCvToThree(p.q));
  const aspect = camera.aspect;
  camera.fov = (2 * Math.atan(Math.tan((cam.hfov_deg * Math.PI) / 360) / aspect) * 180) / Math.PI;
  camera.updateProjectionMatrix();
}

async function setFrame(frame) {
  state.frame = Math.max(0, Math.min(Math.round(frame), maxFrames() - 1));
  dom.slider.value = String(state.frame);
  await Promise.all(panes.map((p) => p.update(state.frame)));
  if (state.follow) followAgent();
  renderPanel(dom, data, panes, state);
  renderPlot(dom, data, state);
  requestRender();
}

function planningFrames() {
  const s = new Set();
  for (const r of data.runs) for (const st of r.steps) s.add(st.frame);
  return [...s].sort((a, b) => a - b);
}

function stepMove(dir) {
  const frames = planningFrames();
  const next = dir > 0 ? frames.find((f) => f > state.frame) : [...frames].reverse().find((f) => f < state.frame);
  if (next !== undefined) return setFrame(next);
  return Promise.resolve();
}

function setLayer(name, on) {
  if (!(name in layers)) throw new Error("no layer " + name);
  layers[name] = on === undefined ? !layers[name] : !!on;
  const box = document.getElementById("toggle-" + name);
  if (box) box.checked = layers[name];
  for (const p of panes) p.applyLayers();
  requestRender();
}

function resize() {
  const w = dom.views.clientWidth / Math.max(1, panes.length), h = dom.views.clientHeight;
  for (const p of panes) p.resize(Math.max(1, Math.floor(w) - 2), Math.max(1, h));
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
  if (state.follow) followAgent();
  requestRender();
}

function pixelStats(index = 0) {
  const p = panes[index];
  p.render();
  const c = document.createElement("canvas");
  c.width = p.canvas.width; c.height = p.canvas.height;
  const g = c.getContext("2d");
  g.drawImage(p.canvas, 0, 0);
  const px = g.getImageData(0, 0, c.width, c.height).data;
  let s = 0, s2 = 0, n = 0, hash = 2166136261;
  for (let i = 0; i < px.length; i += 4) {
    const l = 0.299 * px[i] + 0.587 * px[i + 1] + 0.114 * px[i + 2];
    s += l; s2 += l * l; ++n;
    hash = Math.imul(hash ^ (px[i] ^ (px[i + 1] << 8) ^ (px[i + 2] << 16)), 16777619) >>> 0;
  }
  const mean = s / n;
  return { mean, variance: s2 / n - mean * mean, width: c.width, height: c.height, hash };
}

async function main() {
  if (!data) throw new Error("window.OCCAMVIEW_VIEWER is missing: data/viewer_data.js did not load");
  dom = buildDom(document.getElementById("app"), data, layers);
  camera = new THREE.PerspectiveCamera(60, 1, 0.02, 200);
  camera.up.set(0, 0, 1);
  const shared = data.scenes.map(sceneObjects);
  panes = data.runs.map((r, i) => new Pane(i, r, shared[r.scene_index], camera, dom.views));
  controls = new OrbitControls(camera, dom.views);
  controls.addEventListener("change", requestRender);
  // Start looking at the whole scene (the GT points' bounds) obliquely from above.
  const first = panes[0].pose(0);
  const sc = data.scenes[0];
  let centre = new THREE.Vector3(...first.p), size = 4;
  if (sc.gt_points) {
    const o = sc.gt_points.origin, st = sc.gt_points.step;
    centre = new THREE.Vector3(o[0] + st[0] * 32767, o[1] + st[1] * 32767, o[2] + st[2] * 32767);
    size = Math.hypot(st[0], st[1], st[2]) * 65535;
  }
  controls.target.copy(centre);
  camera.position.copy(centre).add(new THREE.Vector3(-0.45, -0.6, 0.75).multiplyScalar(size));
  controls.update();
  renderTicks(dom, data, maxFrames());
  dom.slider.max = String(maxFrames() - 1);
  dom.slider.addEventListener("input", () => setFrame(Number(dom.slider.value)).catch(fail));
  dom.prev.addEventListener("click", () => stepMove(-1).catch(fail));
  dom.next.addEventListener("click", () => stepMove(1).catch(fail));
  dom.play.addEventListener("click", () => togglePlay());
  for (const name of Object.keys(layers)) {
    document.getElementById("toggle-" + name).addEventListener("change", (e) => setLayer(name, e.target.checked));
  }
  dom.follow.addEventListener("change", (e) => setFollow(e.target.checked));
  window.addEventListener("resize", resize);
  window.addEventListener("keydown", onKey);
  resize();
  await setFrame(maxFrames() - 1);
  for (const w of data.warnings || []) console.warn("viewer:", w);
  api.ready = true;
  document.body.dataset.ready = "1";
  document.getElementById("status").textContent = "ready";
}

function setFollow(on) {
  state.follow = on;
  dom.follow.checked = on;
  controls.enabled = !on;
  if (on) followAgent();
  else { camera.fov = 60; camera.updateProjectionMatrix(); }
  requestRender();
}

let playTimer = null;
function togglePlay() {
  state.playing = !state.playing;
  dom.play.textContent = state.playing ? "⏸" : "▶";
  if (state.playing) {
    playTimer = setInterval(() => {
      if (state.frame >= maxFrames() - 1) { togglePlay(); return; }
      setFrame(state.frame + 1).catch(fail);
    }, 120);
  } else clearInterval(playTimer);
}

const keys = { m: "mesh", p: "proxies", c: "coverage", b: "boxes", k: "candidates", s: "splats", t: "trajectory" };
function onKey(e) {
  if (e.target && e.target.tagName === "INPUT" && e.target.type !== "checkbox" && e.target.type !== "range") return;
  if (e.key === "ArrowRight") stepMove(1).catch(fail);
  else if (e.key === "ArrowLeft") stepMove(-1).catch(fail);
  else if (e.key === ".") setFrame(state.frame + 1).catch(fail);
  else if (e.key === ",") setFrame(state.frame - 1).catch(fail);
  else if (e.key === " ") togglePlay();
  else if (e.key === "f") setFollow(!state.follow);
  else if (keys[e.key]) setLayer(keys[e.key]);
  else return;
  e.preventDefault();
}

api.setFrame = (f) => setFrame(f);
api.gotoStep = (run, k) => {
  const st = data.runs[run].steps[k];
  if (!st) throw new Error(`run ${run} has no planning step ${k}`);
  return setFrame(st.frame);
};
api.toggle = (name, on) => setLayer(name, on);
api.state = () => ({ frame: state.frame, layers: { ...layers }, follow: state.follow,
                     steps: panes.map((p) => (p.stepShown ? p.stepShown.index : null)) });
api.pixelStats = pixelStats;
api.follow = (on) => setFollow(on);

main().catch(fail);
