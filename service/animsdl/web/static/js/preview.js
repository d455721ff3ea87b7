// The 3D preview: the file exported as GLB by /v1/export, played with three.js (vendored, loaded
// only when a preview is opened). Every node of the hierarchy is drawn as a marker, the path each
// animated node travels over the export range as a line, and a frame scrubber with play/pause
// drives the glTF animation; beside it, the value of every channel at that frame as /v1/evaluate
// gives it (the source's own values, not read back from the preview's pose).

import { explain, json, post, withIncludes } from "./api.js";
import { el, setStatus } from "./dom.js";

// Frames per second of the export (frame f is f / FPS seconds in glTF), as /v1/export's default.
const FPS = 24;
// Points per travelled path, and the marker colour the browser tests look for on the canvas.
const PATH_POINTS = 240;
export const MARKER_COLOUR = 0xe0245e;
const PATH_COLOUR = 0x1f6feb;

let library = null;

// three.js, its glTF loader and orbit controls, imported once on first use.
async function three() {
  library ??= Promise.all([
    import("three"),
    import("../vendor/three/examples/jsm/loaders/GLTFLoader.js"),
    import("../vendor/three/examples/jsm/controls/OrbitControls.js"),
  ]).then(([THREE, loader, controls]) => ({ THREE, GLTFLoader: loader.GLTFLoader, OrbitControls: controls.OrbitControls }));
  return library;
}

function parse(GLTFLoader, bytes) {
  return new Promise((resolve, reject) => new GLTFLoader().parse(bytes, "", resolve, reject));
}

// The frames the animation covers: its keyframe times times FPS.
function frameRange(clip) {
  let first = Infinity, last = -Infinity;
  for (const track of clip.tracks) {
    if (!track.times.length) continue;
    first = Math.min(first, track.times[0]);
    last = Math.max(last, track.times[track.times.length - 1]);
  }
  // glTF keeps times as float32 seconds (rounded down by the export): back to frames to 1e-4.
  const frames = (seconds) => Math.round(seconds * FPS * 1e4) / 1e4;
  return Number.isFinite(first) ? [frames(first), frames(last)] : [0, 0];
}

// A marker on every node without a mesh of its own (the export's Dag Nodes are empty nodes).
function markers(THREE, root, size) {
  const geometry = new THREE.SphereGeometry(size, 16, 12);
  const material = new THREE.MeshBasicMaterial({ color: MARKER_COLOUR });
  const nodes = [];
  root.traverse((object) => {
    if (object === root || object.isMesh || object.isLine) return;
    nodes.push(object);
  });
  for (const node of nodes) node.add(new THREE.Mesh(geometry, material));
  return nodes;
}

// The world position of each animated node at PATH_POINTS frames: the path it travels.
function travelled(THREE, scene, pose, nodes, first, last) {
  const paths = new Map(nodes.map((n) => [n, []]));
  const at = new THREE.Vector3();
  for (let i = 0; i < PATH_POINTS; i += 1) {
    const frame = first + ((last - first) * i) / (PATH_POINTS - 1);
    pose(frame);
    scene.updateMatrixWorld(true);
    for (const node of nodes) paths.get(node).push(node.getWorldPosition(at).clone());
  }
  const lines = [];
  for (const points of paths.values()) {
    const moves = points.some((p) => p.distanceToSquared(points[0]) > 0);
    if (moves) lines.push(new THREE.Line(new THREE.BufferGeometry().setFromPoints(points), new THREE.LineBasicMaterial({ color: PATH_COLOUR })));
  }
  return { lines, points: [...paths.values()].flat() };
}

function animatedNodes(clip, root) {
  const names = new Set(clip.tracks.map((t) => t.name.slice(0, t.name.lastIndexOf("."))));
  const found = [];
  root.traverse((object) => {
    if (names.has(object.uuid) || names.has(object.name)) found.push(object);
  });
  return found;
}

function valuesTable(samples) {
  const rows = samples.channels.map((c) => el("tr", {},
    el("th", { scope: "row", text: `${c.name || c.node}` }),
    el("td", { text: c.channel }),
    el("td", { class: "number", text: c.values && c.values[0] !== null ? String(Number(c.values[0].toPrecision(10))) : "not evaluated" })));
  return el("table", { class: "frame-values" },
    el("caption", { text: `Channel values at frame ${samples.times[0]}` }),
    el("thead", {}, el("tr", {}, el("th", { scope: "col", text: "node" }), el("th", { scope: "col", text: "channel" }), el("th", { scope: "col", text: "value" }))),
    el("tbody", {}, ...rows));
}

// Builds the player inside `box` for the exported `bytes`; returns the frame range it plays.
async function player(box, entry, check, bytes) {
  const { THREE, GLTFLoader, OrbitControls } = await three();
  const gltf = await parse(GLTFLoader, bytes);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf6f8fa);
  scene.add(gltf.scene);
  const clip = gltf.animations[0];
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const [first, last] = clip ? frameRange(clip) : [0, 0];
  const action = clip ? mixer.clipAction(clip) : null;
  action?.play();
  // The pose at a frame: the action's time set, then a step of zero (the mixer's own stepping
  // would wrap a looping clip at its end, or stop a finished one at its start).
  const pose = (frame) => {
    if (action) action.time = Math.min(Math.max(frame / FPS, 0), clip.duration);
    mixer.update(0);
  };
  const animated = clip ? animatedNodes(clip, gltf.scene) : [];
  const path = travelled(THREE, scene, pose, animated.length ? animated : [gltf.scene], first, last);
  const bounds = new THREE.Box3().setFromPoints(path.points.length ? path.points : [new THREE.Vector3()]);
  gltf.scene.traverse((o) => { if (!o.isMesh) bounds.expandByPoint(o.getWorldPosition(new THREE.Vector3())); });
  const size = Math.max(bounds.getSize(new THREE.Vector3()).length(), 1);
  markers(THREE, gltf.scene, size / 60);
  for (const line of path.lines) scene.add(line);
  const grid = new THREE.GridHelper(size * 2, 20, 0x9aa4ae, 0xd0d7de);
  grid.position.copy(bounds.getCenter(new THREE.Vector3()));
  grid.position.y = bounds.min.y;
  scene.add(grid);

  const canvas = el("canvas", { class: "preview-canvas", width: 640, height: 400, "aria-label": `3D preview of ${entry.path}`, role: "img" });
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
  const camera = new THREE.PerspectiveCamera(45, 640 / 400, size / 1000, size * 100);
  const centre = bounds.getCenter(new THREE.Vector3());
  camera.position.copy(centre).add(new THREE.Vector3(size * 0.9, size * 0.7, size * 1.1));
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.update();

  const scrub = el("input", { type: "range", min: first, max: last, step: "any", value: first, "aria-label": "Preview frame" });
  const number = el("output", { class: "frame", "aria-live": "off" });
  const play = el("button", { type: "button", class: "play", text: "Play" });
  const values = el("div", { class: "values" });
  box.replaceChildren(canvas, el("div", { class: "transport" }, play, el("label", {}, "Preview frame ", scrub), number), values);

  let frame = first, playing = false, previous = 0, pending = null, asked = null;
  const draw = () => {
    pose(frame);
    renderer.render(scene, camera);
    box.dataset.frame = String(frame);
  };
  const showValues = () => {
    clearTimeout(pending);
    pending = setTimeout(async () => {
      asked?.abort();
      asked = new AbortController();
      try {
        const response = await post("/v1/evaluate", withIncludes(entry, check.batch), { times: String(frame) }, asked.signal);
        values.replaceChildren(valuesTable(await json(response)));
      } catch (error) {
        if (error.name !== "AbortError") values.replaceChildren(el("p", { class: "broken", text: error.message }));
      }
    }, 120);
  };
  const goTo = (value) => {
    frame = Math.min(last, Math.max(first, value));
    scrub.value = String(frame);
    number.textContent = frame.toFixed(2);
    draw();
    if (!playing) showValues();
  };
  const tick = (now) => {
    if (!playing) return;
    const next = frame + ((now - previous) / 1000) * FPS;
    previous = now;
    goTo(next > last ? first : next);
    requestAnimationFrame(tick);
  };
  play.addEventListener("click", () => {
    playing = !playing;
    play.textContent = playing ? "Pause" : "Play";
    play.setAttribute("aria-pressed", String(playing));
    if (playing) { previous = performance.now(); requestAnimationFrame(tick); } else showValues();
  });
  scrub.addEventListener("input", () => goTo(Number(scrub.value)));
  controls.addEventListener("change", () => renderer.render(scene, camera));
  box.goTo = goTo;
  goTo(first);
  return [first, last];
}

// The preview's section for one checked file of `check`: a button that exports and plays it.
export function preview(entry, check) {
  const box = el("div", { class: "preview", "aria-live": "polite" });
  const status = el("p", { class: "preview-status" });
  const open = el("button", { type: "button", text: "Show the 3D preview" });
  open.addEventListener("click", async () => {
    open.disabled = true;
    setStatus(status, "Exporting to glTF…", true);
    try {
      const response = await post("/v1/export", [["file", entry]], { to: "glb" }, check.signal);
      if (!response.ok) throw new Error(await explain(response));
      const [first, last] = await player(box, entry, check, await response.arrayBuffer());
      setStatus(status, `Playing frames ${first} to ${last} at ${FPS} frames per second.`);
      open.remove();
    } catch (error) {
      setStatus(status, `No preview: ${error.message}`);
      open.disabled = false;
    }
  });
  return el("div", { class: "preview-panel" }, open, status, box);
}
