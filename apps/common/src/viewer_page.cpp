// The page of viewer.html (clutterest_app/viewer.hpp): HTML, CSS and the script that decodes the
// embedded data (docs/viewer.md) and draws it with three.js r111 (global THREE, non-module builds,
// which load from file://).
#include <string>

namespace clutterest_app {

namespace {

constexpr const char* kHead = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>clutterest viewer</title>
<style>
html, body { margin: 0; height: 100%; overflow: hidden; font: 13px sans-serif; background: #20242a; color: #ddd; }
#view { position: absolute; inset: 0; }
#panel { position: absolute; left: 8px; top: 8px; background: rgba(20,22,26,0.85); padding: 8px 10px; border-radius: 4px; max-width: 330px; }
#panel label { display: block; }
#legend { position: absolute; right: 10px; bottom: 12px; background: rgba(20,22,26,0.85); padding: 6px 8px; border-radius: 4px; }
#bar { width: 200px; height: 12px; margin: 3px 0; }
#info { position: absolute; right: 10px; top: 8px; background: rgba(20,22,26,0.85); padding: 8px 10px; border-radius: 4px; min-width: 200px; white-space: pre; }
#message { color: #f88; }
#slider { width: 220px; }
</style></head>
<body>
<div id="view"></div>
<div id="panel"><b id="title"></b><br>
step <input id="slider" type="range" min="0" max="0" value="0"> <span id="steplabel"></span>
<div id="layers"></div><div id="stepinfo"></div><div id="message"></div></div>
<div id="info">click an object</div>
<div id="legend">fused uncertainty<canvas id="bar" width="200" height="12"></canvas><br><span>0</span><span style="float:right">1</span></div>
<script src="viewer_files/three.min.js"></script>
<script src="viewer_files/OrbitControls.js"></script>
<script type="application/json" id="clutterest-data">)HTML";

constexpr const char* kTail = R"HTML(</script>
<script>
"use strict";
(function () {
  const body = document.body;
  const errors = [];
  window.addEventListener("error", function (e) { errors.push(String(e.message)); body.dataset.errors = errors.join("; "); });
  const data = JSON.parse(document.getElementById("clutterest-data").textContent);

  // ---- decoding (docs/viewer.md) ----
  function bytes(i) {
    if (i < 0) return new Uint8Array(0);
    const s = atob(data.blobs[i]), out = new Uint8Array(s.length);
    for (let k = 0; k < s.length; ++k) out[k] = s.charCodeAt(k);
    return out;
  }
  function positions(i) {
    const b = bytes(i), q = new Uint16Array(b.buffer, 0, b.length / 2), out = new Float32Array(q.length);
    const m = data.box.min, st = data.box.step;
    for (let k = 0; k < q.length; ++k) out[k] = m[k % 3] + st[k % 3] * q[k];
    return out;
  }
  function faces(i) { const b = bytes(i); return new Uint32Array(b.buffer, 0, b.length / 4); }
  const cmap = data.colormap;
  function color(t) {  // draw.hpp's colormap: piecewise linear through 9 knots
    t = Math.min(1, Math.max(0, isFinite(t) ? t : 0)) * 8;
    const i = Math.min(7, Math.floor(t)), f = t - i, a = cmap[i], b = cmap[i + 1];
    return [Math.round(a[0] + f * (b[0] - a[0])), Math.round(a[1] + f * (b[1] - a[1])), Math.round(a[2] + f * (b[2] - a[2]))];
  }
  function colors(i) {
    const u = bytes(i), out = new Float32Array(u.length * 3);
    for (let k = 0; k < u.length; ++k) { const c = color(u[k] / 255); out[3 * k] = c[0] / 255; out[3 * k + 1] = c[1] / 255; out[3 * k + 2] = c[2] / 255; }
    return out;
  }
  const nSteps = data.steps.length;
  const nObjects = data.objects.length > 0 ? data.objects.length : data.steps[0].estimates.length;
  document.getElementById("title").textContent = data.title || "clutterest episode";
  const bar = document.getElementById("bar").getContext("2d");
  for (let x = 0; x < 200; ++x) { const c = color(x / 199); bar.fillStyle = "rgb(" + c.join(",") + ")"; bar.fillRect(x, 0, 1, 12); }

  const layerNames = { observed: "observed cloud", shape: "completed shape", hidden: "hidden extent", truth: "true mesh",
                       push: "push (planned)", path: "pusher's path", map: "uncertainty map" };
  const layerOn = {};
  const layersDiv = document.getElementById("layers");
  Object.keys(layerNames).forEach(function (k) {
    layerOn[k] = true;
    const l = document.createElement("label"), c = document.createElement("input");
    c.type = "checkbox"; c.checked = true; c.id = "layer-" + k;
    c.addEventListener("change", function () { layerOn[k] = c.checked; applyLayers(); });
    l.appendChild(c); l.appendChild(document.createTextNode(" " + layerNames[k])); layersDiv.appendChild(l);
  });

  // ---- the scene ----
  let renderer = null, scene = null, camera = null, controls = null, group = null;
  const message = document.getElementById("message");
  try {
    if (typeof THREE === "undefined") throw new Error("three.js did not load (viewer_files/three.min.js)");
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(window.innerWidth, window.innerHeight);
    renderer.setClearColor(0x20242a);
    document.getElementById("view").appendChild(renderer.domElement);
    scene = new THREE.Scene();
    camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, 0.01, 20);
    camera.up.set(0, 0, 1);
    controls = new THREE.OrbitControls(camera, renderer.domElement);
    scene.add(new THREE.AmbientLight(0xffffff, 1.0));
    body.dataset.webgl = "ok";
  } catch (e) {
    renderer = null;
    body.dataset.webgl = "failed: " + e.message;
    message.textContent = "3D view unavailable: " + e.message;
  }

  function pointsObject(pos, col, size, opacity, fixedColor) {
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.BufferAttribute(pos, 3));
    const opts = { size: size, sizeAttenuation: true, transparent: opacity < 1, opacity: opacity, depthWrite: opacity >= 1 };
    if (col) { g.setAttribute("color", new THREE.BufferAttribute(col, 3)); opts.vertexColors = THREE.VertexColors; }
    else opts.color = fixedColor;
    return new THREE.Points(g, new THREE.PointsMaterial(opts));
  }
  function onTop(o) {  // drawn over the heap: the push is the point of the step
    o.traverse(function (x) { if (x.material) { x.material.depthTest = false; x.material.transparent = true; } x.renderOrder = 10; });
    return o;
  }
  function mapTexture(m) {
    const v = bytes(m.values), w = m.width, h = m.height, rgba = new Uint8Array(w * h * 4);
    for (let y = 0; y < h; ++y) for (let x = 0; x < w; ++x) {
      const s = v[y * w + x], d = ((h - 1 - y) * w + x) * 4;  // row 0 is y_max: the texture's top
      if (s === 0) continue;
      const c = color((s - 1) / 254);
      rgba[d] = c[0]; rgba[d + 1] = c[1]; rgba[d + 2] = c[2]; rgba[d + 3] = 220;
    }
    const t = new THREE.DataTexture(rgba, w, h, THREE.RGBAFormat);
    t.minFilter = THREE.NearestFilter; t.magFilter = THREE.NearestFilter; t.generateMipmaps = false; t.needsUpdate = true;
    return t;
  }

  let current = 0, layers = {}, pickables = [];
  const stats = { shapePoints: 0, observedPoints: 0, hiddenPoints: 0, truthObjects: 0, push: false, path: false, map: false };
  function buildStep(i) {
    const st = data.steps[i];
    stats.shapePoints = 0; stats.observedPoints = 0; stats.hiddenPoints = 0; stats.truthObjects = st.truth.length;
    stats.push = !!st.push; stats.path = !!(st.push && st.push.path); stats.map = !!st.map;
    const decoded = st.estimates.map(function (e) {
      const d = { e: e, shape: positions(e.shape), partial: positions(e.partial), hidden: positions(e.hidden) };
      stats.shapePoints += d.shape.length / 3; stats.observedPoints += d.partial.length / 3; stats.hiddenPoints += d.hidden.length / 3;
      return d;
    });
    if (!renderer) return;
    if (group) { group.traverse(function (o) { if (o.geometry) o.geometry.dispose(); if (o.material) { if (o.material.map) o.material.map.dispose(); o.material.dispose(); } }); scene.remove(group); }
    group = new THREE.Group(); scene.add(group);
    layers = {}; pickables = [];
    Object.keys(layerNames).forEach(function (k) { layers[k] = new THREE.Group(); group.add(layers[k]); });
    decoded.forEach(function (d, j) {
      if (d.partial.length) layers.observed.add(pointsObject(d.partial, null, 0.002, 1, 0xb0b4ba));
      if (d.shape.length) { const p = pointsObject(d.shape, colors(d.e.shape_u), 0.004, 1); p.userData.estimate = j; layers.shape.add(p); pickables.push(p); }
      if (d.hidden.length) layers.hidden.add(pointsObject(d.hidden, colors(d.e.hidden_u), 0.003, 0.35));
    });
    st.truth.forEach(function (t) {
      const o = data.objects[t.object], g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.BufferAttribute(positions(t.vertices), 3));
      g.setIndex(new THREE.BufferAttribute(faces(o.faces), 1));
      const w = new THREE.LineSegments(new THREE.WireframeGeometry(g), new THREE.LineBasicMaterial({ color: 0x66ccff, transparent: true, opacity: 0.25 }));
      g.dispose(); layers.truth.add(w);
    });
    if (st.push) {
      const a = new THREE.Vector3().fromArray(st.push.start), b = new THREE.Vector3().fromArray(st.push.end);
      const dir = b.clone().sub(a), len = dir.length();
      const arrow = new THREE.ArrowHelper(dir.normalize(), a, len, 0xff2020, 0.03, 0.018);
      layers.push.add(onTop(arrow));
      if (st.push.path) {
        const pts = st.push.path.map(function (p) { return new THREE.Vector3().fromArray(p); });
        layers.path.add(onTop(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color: 0xffa020 }))));
      }
    }
    if (st.map) {
      const m = st.map, w = m.width * m.resolution, h = m.height * m.resolution;
      const plane = new THREE.Mesh(new THREE.PlaneGeometry(w, h), new THREE.MeshBasicMaterial({ map: mapTexture(m), transparent: true, side: THREE.DoubleSide, depthWrite: false }));
      plane.position.set(m.x_min + w / 2, m.y_max - h / 2, 0.0005);
      layers.map.add(plane);
      const table = new THREE.Mesh(new THREE.PlaneGeometry(w, h), new THREE.MeshBasicMaterial({ color: 0x3a3f47, side: THREE.DoubleSide }));
      table.position.set(m.x_min + w / 2, m.y_max - h / 2, -0.0005);
      group.add(table);
    }
    applyLayers();
  }
  function applyLayers() { Object.keys(layers).forEach(function (k) { layers[k].visible = layerOn[k]; }); render(); }
  function render() { if (renderer) renderer.render(scene, camera); }
  function fmt(x, d) { return x === null || x === undefined || !isFinite(x) ? "-" : Number(x).toFixed(d); }
  function describe(j) {
    const st = data.steps[current], e = st.estimates[j], o = e.object >= 0 ? data.objects[e.object] : null;
    const vis = st.visible && e.object >= 0 ? st.visible[e.object] : null;
    return "estimate " + j + " (instance " + e.instance + ", track " + e.track + ")\n" +
      "object " + (o ? o.id + " " + o.name : "unknown") + "\n" +
      "visible fraction " + fmt(vis, 2) + "\n" +
      "uncertainty " + fmt(e.uncertainty, 3) + " (scale " + fmt(e.scale_uncertainty, 3) + ")" + (e.fallback ? ", fallback" : "") + "\n" +
      "CD before " + (o ? fmt(o.cd_before * 1000, 2) : "-") + " mm, after " + (o ? fmt(o.cd_after * 1000, 2) : "-") + " mm";
  }
  function setStep(i) {
    current = Math.max(0, Math.min(nSteps - 1, i | 0));
    document.getElementById("slider").value = current;
    buildStep(current);
    const st = data.steps[current];
    document.getElementById("steplabel").textContent = current + " / " + (nSteps - 1);
    let umax = 0; st.estimates.forEach(function (e) { if (isFinite(e.uncertainty)) umax = Math.max(umax, e.uncertainty); });
    document.getElementById("stepinfo").textContent = st.estimates.length + " objects, max uncertainty " + fmt(umax, 3) +
      (st.push ? "; push on estimate " + st.push.estimate + (st.push.outcome ? " (" + st.push.outcome + ")" : "") : "; stop: " + st.stop);
    body.dataset.step = String(current);
    body.dataset.points = String(stats.shapePoints);
    if (renderer) body.dataset.probe = JSON.stringify(probe());
  }
  // Where things land on screen at this step: each estimate's observed centroid, and points on the push arrow
  // 10 % (push), 50 % and 90 % along it (push_points; the browser test reads pixels there).
  function screen(p) { const v = new THREE.Vector3().fromArray(p).project(camera); return [Math.round((v.x + 1) / 2 * window.innerWidth), Math.round((1 - v.y) / 2 * window.innerHeight)]; }
  function probe() {
    const st = data.steps[current];
    const out = { estimates: st.estimates.map(function (e) {
      const p = positions(e.partial); if (!p.length) return null;
      const c = [0, 0, 0]; for (let k = 0; k < p.length; ++k) c[k % 3] += p[k] / (p.length / 3);
      return screen(c);
    }) };
    if (st.push) {
      const a = st.push.start, b = st.push.end;
      out.push_points = [0.1, 0.5, 0.9].map(function (t) { return screen([0, 1, 2].map(function (k) { return a[k] + t * (b[k] - a[k]); })); });
      out.push = out.push_points[0];
    }
    return out;
  }
  const slider = document.getElementById("slider");
  slider.max = String(nSteps - 1);
  slider.addEventListener("input", function () { setStep(Number(slider.value)); });

  let pick = function () { return ""; };
  if (renderer) {
    // Look at the objects of step 0 from the front, above.
    const c = new THREE.Vector3(0, 0, 0); let n = 0;
    data.steps[0].estimates.forEach(function (e) { const p = positions(e.partial); for (let k = 0; k < p.length; k += 3) { c.x += p[k]; c.y += p[k + 1]; c.z += p[k + 2]; ++n; } });
    if (n > 0) c.multiplyScalar(1 / n);
    camera.position.set(c.x, c.y - 0.6, c.z + 0.65);
    controls.target.copy(c); controls.update();
    controls.addEventListener("change", render);
    window.addEventListener("resize", function () {
      camera.aspect = window.innerWidth / window.innerHeight; camera.updateProjectionMatrix();
      renderer.setSize(window.innerWidth, window.innerHeight); render();
    });
    const ray = new THREE.Raycaster(), mouse = new THREE.Vector2();
    ray.params.Points.threshold = 0.004;
    let down = null;
    renderer.domElement.addEventListener("pointerdown", function (ev) { down = [ev.clientX, ev.clientY]; });
    pick = function (x, y) {
      mouse.set(x / window.innerWidth * 2 - 1, -y / window.innerHeight * 2 + 1);
      ray.setFromCamera(mouse, camera);
      const hits = layerOn.shape ? ray.intersectObjects(pickables) : [];
      const text = hits.length ? describe(hits[0].object.userData.estimate) : "click an object";
      document.getElementById("info").textContent = text;
      return hits.length ? text : "";
    };
    renderer.domElement.addEventListener("pointerup", function (ev) {
      if (!down || Math.abs(ev.clientX - down[0]) + Math.abs(ev.clientY - down[1]) > 4) return;  // a drag, not a click
      pick(ev.clientX, ev.clientY);
    });
  }
  // viewer.html#step=2&layers=shape,push: the step and the layers shown at load (tests, links).
  const opts = {};
  (location.hash || "").replace(/^#/, "").split("&").forEach(function (kv) { const p = kv.split("="); if (p[0]) opts[p[0]] = decodeURIComponent(p[1] || ""); });
  if (opts.layers !== undefined) {
    const on = opts.layers.split(",");
    Object.keys(layerOn).forEach(function (k) { layerOn[k] = on.indexOf(k) >= 0; document.getElementById("layer-" + k).checked = layerOn[k]; });
  }
  setStep(opts.step !== undefined ? Number(opts.step) : 0);
  if (opts.pick !== undefined) { const xy = opts.pick.split(",").map(Number); body.dataset.picked = pick(xy[0], xy[1]); }  // #pick=x,y: a click there
  // For tests and scripts: the decoded data and the controls.
  window.clutterestViewer = { data: data, setStep: setStep, stats: stats, describe: describe, color: color,
                              screen: screen, probe: probe, pick: function (x, y) { return pick(x, y); } };
  body.dataset.loadMs = String(Math.round(performance.now()));  // from navigation to the scene built
  body.dataset.ready = nObjects + " objects, " + nSteps + " steps";
})();
</script>
</body></html>
)HTML";

}  // namespace

std::string viewer_page(const std::string& data_json) { return std::string(kHead) + data_json + kTail; }

}  // namespace clutterest_app
