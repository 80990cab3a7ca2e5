// SPDX-License-Identifier: GPL-3.0-or-later
// The retrieval user interface of §3.3 (Fig. 3.10): the operating view
// picks a query and a strategy, the thumbnail view lists the ranked models
// left to right and top to bottom, and the model view shows one model,
// turned by dragging, with its parts' salience. The state lives in the URL
// (?id=&strategy=&top=&refine=&rotation=&mirror=&view=, or upload=&name=
// for a query by an uploaded mesh, which the server keeps), so a result
// page can be linked. Plain JavaScript, no build step.
"use strict";

const $ = (id) => document.getElementById(id);
// the strategy's default and choices come from the server (/api/models)
const kDefaults = { strategy: "", top: "10", refine: "8", rotation: "table", mirror: "1" };

function readState() {
  const q = new URLSearchParams(window.location.search);
  const s = {};
  for (const k of ["id", "upload", "name", "strategy", "top", "refine", "rotation", "mirror", "view"]) {
    const v = q.get(k);
    s[k] = v !== null && v !== "" ? v : kDefaults[k] || null;
  }
  return s;
}

function writeState(s) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(s)) if (v !== null && v !== undefined) q.set(k, v);
  window.history.pushState(null, "", "?" + q.toString());
}

async function getJson(url, options) {
  const res = await fetch(url, options);
  let body = null;
  try {
    body = await res.json();
  } catch (e) {
    throw new Error(url + ": answer is not JSON (" + res.status + ")");
  }
  if (!res.ok) throw new Error(body && body.error ? body.error : res.status + " " + url);
  return body;
}

function setStatus(text, isError) {
  const el = $("status");
  el.textContent = text;
  el.className = isError ? "error" : "";
}

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "class") e.className = v;
    else if (k.startsWith("data-")) e.setAttribute(k, v);
    else e[k] = v;
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

let models = [];
const byId = new Map();

// ------------------------------------------------------------ operating view

function fillForm(s) {
  const sel = $("query-id");
  sel.replaceChildren(el("option", { value: "" }, "(choose a model)"));
  for (const m of models) {
    const label = m.label ? " [" + m.label + "]" : "";
    const opt = el("option", { value: String(m.id) }, m.id + ": " + m.name + label);
    if (m.status !== "indexed") {
      opt.disabled = true;
      opt.textContent += " (failed: " + m.failure + ")";
    }
    sel.append(opt);
  }
  sel.value = s.id || "";
  $("strategy").value = s.strategy;
  $("top").value = s.top;
  $("refine").value = s.refine;
  $("rotation").value = s.rotation;
  $("mirror").checked = s.mirror !== "0";
}

function formState() {
  const s = readState();
  s.id = $("query-id").value || null;
  if (s.id) { s.upload = null; s.name = null; }
  s.strategy = $("strategy").value;
  s.top = $("top").value;
  s.refine = $("refine").value;
  s.rotation = $("rotation").value;
  s.mirror = $("mirror").checked ? "1" : "0";
  s.view = s.id;
  return s;
}

function queryString(s) {
  const q = new URLSearchParams();
  for (const k of ["strategy", "top", "refine", "rotation", "mirror"]) q.set(k, s[k]);
  return q.toString();
}

// ------------------------------------------------------------ thumbnail view

function card(m, result) {
  const li = el("li", { class: "result", "data-id": String(m.id) });
  if (m.status !== "indexed") li.classList.add("failed");
  li.append(el("img", { src: m.thumbnail, alt: m.name, loading: "lazy" }));
  if (result) {
    li.setAttribute("data-rank", String(result.rank));
    li.setAttribute("data-score", String(result.score));
    li.append(el("span", { class: "rank" }, "#" + result.rank),
              el("span", { class: "score" }, result.score.toFixed(4)));
  } else {
    li.append(el("span", { class: "rank" }, "id " + m.id));
  }
  li.append(el("span", { class: "label" }, m.label || (m.status === "indexed" ? "—" : "failed")),
            el("span", { class: "path", title: m.path }, el("bdi", {}, m.path)));
  if (m.status === "indexed")
    li.addEventListener("click", () => {
      const s = readState();
      s.view = String(m.id);
      writeState(s);
      showModel(m.id);
      markSelected(m.id);
    });
  return li;
}

function markSelected(id) {
  for (const li of $("results").children)
    li.classList.toggle("selected", li.getAttribute("data-id") === String(id));
}

function showAll() {
  $("results-title").textContent = "Models in the database (" + models.length + ")";
  $("results").replaceChildren(...models.map((m) => card(m, null)));
}

function showResults(answer, title) {
  $("results-title").textContent = title;
  const items = answer.results.map((r) => {
    const m = byId.get(r.id) || { id: r.id, name: r.path, path: r.path, label: r.label,
                                 status: "indexed", thumbnail: "/api/models/" + r.id + "/thumbnail.png" };
    return card(m, r);
  });
  $("results").replaceChildren(...items);
  setStatus(answer.candidates + " candidates, " + answer.exact_evaluations +
            " exact rotation searches, " + answer.query_seconds.toFixed(3) + " s");
}

async function runQuery(s) {
  const m = byId.get(Number(s.id));
  setStatus("searching…");
  const answer = await getJson("/api/query?id=" + encodeURIComponent(s.id) + "&" + queryString(s));
  showResults(answer, "Ranked against " + (m ? m.name : "model " + s.id) + " (" + s.strategy + ")");
}

async function runUpload(file, s) {
  setStatus("describing " + file.name + "…");
  const answer = await getJson("/api/query?name=" + encodeURIComponent(file.name) + "&" + queryString(s),
                               { method: "POST", body: file, headers: { "Content-Type": "application/octet-stream" } });
  showResults(answer, uploadTitle(file.name, answer, s));
  // the server keeps the upload: its key makes this page linkable
  writeState({ ...s, id: null, view: null, upload: answer.query.upload, name: file.name });
}

function uploadTitle(name, answer, s) {
  return "Ranked against the uploaded " + name + " (" + answer.query.parts + " parts, " + s.strategy + ")";
}

async function runUploadLink(s) {
  setStatus("searching…");
  const answer = await getJson("/api/query?upload=" + encodeURIComponent(s.upload) + "&" + queryString(s));
  showResults(answer, uploadTitle(s.name || "mesh", answer, s));
}

// ------------------------------------------------------------ model view

const kView = { yaw: -0.6, pitch: 0.45, zoom: 1.0, panX: 0, panY: 0 };
const view = { mesh: null, ...kView };

function fmt(x) { return Number(x).toFixed(3); }

async function showModel(id) {
  const m = await getJson("/api/models/" + encodeURIComponent(id));
  $("model-title").textContent = "Model " + m.id + ": " + m.name;
  const facts = [["path", m.path], ["label", m.label || "—"], ["faces", m.face_count],
                 ["vertices", m.vertex_count], ["sphere map", m.sphere_path || "—"],
                 ["genus", m.genus === null ? "—" : m.genus]];
  $("model-facts").replaceChildren(...facts.flatMap(([k, v]) => [el("dt", {}, k), el("dd", {}, v)]));
  const rows = m.parts.map((p) => el("tr", { class: "part", "data-index": String(p.index) },
    el("td", {}, el("span", { class: "swatch", style: "" }), p.is_body ? "body" : "part " + p.index),
    el("td", {}, p.face_count), el("td", {}, fmt(p.area_fraction)),
    el("td", {}, p.is_body ? "—" : fmt(p.protrusion)), el("td", {}, p.is_body ? "—" : fmt(p.boundary_strength)),
    el("td", {}, p.is_body ? "—" : fmt(p.relative_size))));
  rows.forEach((r, i) => { r.querySelector(".swatch").style.background = m.parts[i].colour; });
  $("parts-table").tBodies[0].replaceChildren(...rows);
  try {
    view.mesh = await getJson("/api/models/" + encodeURIComponent(id) + "/mesh");
    draw();
  } catch (e) {
    view.mesh = null;
    draw();
    setStatus("model view: " + e.message, true);
  }
}

function hexToRgb(h) {
  const n = parseInt(h.slice(1), 16);
  return [(n >> 16) & 255, (n >> 8) & 255, n & 255];
}

// Flat-shaded triangles, sorted back to front (painter's algorithm).
function draw() {
  const canvas = $("model-canvas");
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const g = view.mesh;
  if (!g) return;
  const cy = Math.cos(view.yaw), sy = Math.sin(view.yaw);
  const cp = Math.cos(view.pitch), sp = Math.sin(view.pitch);
  const P = g.positions, n = P.length / 3;
  const X = new Float32Array(n), Y = new Float32Array(n), Z = new Float32Array(n);
  for (let i = 0; i < n; ++i) {
    const x = P[3 * i], y = P[3 * i + 1], z = P[3 * i + 2];
    const x1 = cy * x + sy * z, z1 = -sy * x + cy * z;
    X[i] = x1;
    Y[i] = cp * y - sp * z1;
    Z[i] = sp * y + cp * z1;
  }
  const T = g.triangles, f = T.length / 3;
  const depth = new Float32Array(f), order = new Uint32Array(f);
  for (let t = 0; t < f; ++t) {
    depth[t] = Z[T[3 * t]] + Z[T[3 * t + 1]] + Z[T[3 * t + 2]];
    order[t] = t;
  }
  order.sort((a, b) => depth[a] - depth[b]);
  const s = 0.46 * Math.min(canvas.width, canvas.height) * view.zoom;
  const ox = canvas.width / 2 + view.panX, oy = canvas.height / 2 + view.panY;
  const colours = g.part_colours.map(hexToRgb);
  const L = [-0.4, 0.6, 1.0], ln = Math.hypot(...L);
  for (const t of order) {
    const a = T[3 * t], b = T[3 * t + 1], c = T[3 * t + 2];
    const ux = X[b] - X[a], uy = Y[b] - Y[a], uz = Z[b] - Z[a];
    const vx = X[c] - X[a], vy = Y[c] - Y[a], vz = Z[c] - Z[a];
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const nn = Math.hypot(nx, ny, nz) || 1;
    const light = 0.3 + 0.7 * Math.abs((nx * L[0] + ny * L[1] + nz * L[2]) / (nn * ln));
    const label = g.parts[t];
    const base = label >= 0 && label < colours.length ? colours[label] : [190, 190, 190];
    const col = "rgb(" + Math.round(base[0] * light) + "," + Math.round(base[1] * light) + "," + Math.round(base[2] * light) + ")";
    ctx.fillStyle = col;
    ctx.strokeStyle = col;
    ctx.beginPath();
    ctx.moveTo(ox + s * X[a], oy - s * Y[a]);
    ctx.lineTo(ox + s * X[b], oy - s * Y[b]);
    ctx.lineTo(ox + s * X[c], oy - s * Y[c]);
    ctx.closePath();
    ctx.fill();
    ctx.stroke();
  }
}

function setupCanvas() {
  const canvas = $("model-canvas");
  let last = null;
  // drag turns the model; shift-drag or the right or middle button pans;
  // the wheel zooms; a double click puts the view back
  canvas.addEventListener("pointerdown", (e) => { last = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener("pointerup", () => { last = null; });
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointermove", (e) => {
    if (!last) return;
    const dx = e.clientX - last[0], dy = e.clientY - last[1];
    if (e.shiftKey || (e.buttons & 6) !== 0) {
      // canvas pixels per CSS pixel, so the model follows the pointer
      const k = canvas.width / (canvas.clientWidth || canvas.width);
      view.panX += dx * k;
      view.panY += dy * k;
    } else {
      view.yaw += dx * 0.01;
      view.pitch = Math.max(-1.5, Math.min(1.5, view.pitch + dy * 0.01));
    }
    last = [e.clientX, e.clientY];
    draw();
  });
  canvas.addEventListener("dblclick", () => { Object.assign(view, kView); draw(); });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    view.zoom = Math.max(0.2, Math.min(8, view.zoom * Math.exp(-e.deltaY * 0.001)));
    draw();
  }, { passive: false });
}

// ------------------------------------------------------------ start

async function render() {
  const s = readState();
  fillForm(s);
  const jobs = [];
  if (s.upload) jobs.push(runUploadLink(s));
  else if (s.id) jobs.push(runQuery(s));
  else showAll();
  const shown = s.view || s.id;
  if (shown) jobs.push(showModel(shown).then(() => markSelected(shown)));
  await Promise.all(jobs);
  if (shown) markSelected(shown);
}

async function main() {
  setupCanvas();
  try {
    const list = await getJson("/api/models");
    models = list.models;
    for (const m of models) byId.set(m.id, m);
    kDefaults.strategy = list.default_strategy;
    $("strategy").replaceChildren(...list.strategies.map((st) =>
      el("option", { value: st.name }, st.description)));
    $("database").textContent = list.database + ": " + list.count + " models, " + list.indexed + " indexed";
    await render();
    document.body.dataset.state = "ready";
  } catch (e) {
    setStatus(e.message, true);
    document.body.dataset.state = "error";
  }
  $("query-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    const s = formState();
    if (!s.id && !s.upload) { setStatus("choose a model first, or upload a mesh", true); return; }
    writeState(s);
    try { await render(); } catch (err) { setStatus(err.message, true); }
  });
  $("upload-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    const file = $("upload-file").files[0];
    if (!file) { setStatus("choose a mesh file first", true); return; }
    try { await runUpload(file, formState()); } catch (err) { setStatus(err.message, true); }
  });
  window.addEventListener("popstate", () => { render().catch((err) => setStatus(err.message, true)); });
}

main();
