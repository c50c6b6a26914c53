// Sketchify's page: no framework, no network but this server.
"use strict";

const $ = (id) => document.getElementById(id);
const S = {
  info: null, photo: null, photoURL: null, style: null, values: {},
  rasterBlob: null, svgJob: null, svgSeq: 0, previewSeq: 0, inFlight: false, pending: null,
  paintJob: null,
};
const PREVIEW_SIDE = 384;

// ---------- messages ----------
function showError(text) {
  const m = $("message");
  m.textContent = text; m.className = ""; m.hidden = false;
}
function showInfo(text) {
  const m = $("message");
  m.textContent = text; m.className = "info"; m.hidden = false;
}
function clearMessage() { $("message").hidden = true; }

async function failure(resp) {
  let text = `${resp.status} ${resp.statusText}`;
  try { const j = await resp.json(); if (j && j.error) text = j.error; } catch (e) { /* not JSON */ }
  return text;
}

async function api(path, opts = {}) {
  const resp = await fetch(path, opts);
  if (!resp.ok) throw new Error(await failure(resp));
  return resp;
}
const postJSON = (path, body) => api(path, {
  method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });

// ---------- parameter sliders ----------
// Real parameters whose documented range is much wider than their default get a logarithmic
// scale (ranges from 0 or above; the left end is the range's lower end) or a cubic one centred
// on the default (ranges across 0): fine steps near the default, the whole range reachable.
function scaleFor(p) {
  const lo = p.lo, hi = p.hi, d = Number(p.default);
  if (p.kind === "int") {
    return { n: hi - lo, toValue: (u) => lo + Math.round(u), toPos: (v) => v - lo };
  }
  const span = hi - lo;
  const eps = Math.pow(10, Math.floor(Math.log10(span)) - 4);
  const clamp = (v) => {
    if (p.lo_open && v <= lo) v = lo + eps;
    if (p.hi_open && v >= hi) v = hi - eps;
    return Math.min(hi, Math.max(lo, v));
  };
  const round = (v) => clamp(Number(Number(v).toPrecision(3)));
  const wide = span / Math.max(Math.abs(d), span / 1e4) > 15 && d > lo && d < hi;
  const N = 1000;
  if (!wide) {
    return { n: N, toValue: (u) => round(lo + span * u / N), toPos: (v) => Math.round((v - lo) / span * N) };
  }
  if (lo >= 0 && d > 0) {
    const a = Math.log(lo > 0 ? lo : d / 100), b = Math.log(hi);
    return {
      n: N,
      toValue: (u) => (u <= 0 ? clamp(lo) : round(Math.exp(a + (b - a) * u / N))),
      toPos: (v) => (v <= Math.exp(a) ? 0 : Math.round((Math.log(v) - a) / (b - a) * N)),
    };
  }
  return {
    n: N,
    toValue: (u) => {
      const t = (u - N / 2) / (N / 2);
      return round(d + (t >= 0 ? hi - d : d - lo) * t * t * t);
    },
    toPos: (v) => {
      const r = v >= d ? (v - d) / (hi - d) : -(d - v) / (d - lo);
      return Math.round(N / 2 + Math.cbrt(r) * N / 2);
    },
  };
}

function buildControls() {
  const st = S.info.styles.find((s) => s.name === S.style);
  $("style-desc").innerHTML = "";
  $("style-desc").append(st.description);
  if (st.best_for) {
    const b = document.createElement("span");
    b.textContent = `Best for ${st.best_for}.`;
    b.className = "best";
    $("style-desc").append(b);
  }
  const box = $("sliders");
  box.innerHTML = "";
  S.values = {};
  for (const p of st.params.filter((q) => q.key)) {
    const div = document.createElement("div");
    div.className = "param";
    const top = document.createElement("div");
    top.className = "top";
    const name = document.createElement("label");
    name.className = "name"; name.textContent = p.label || p.name; name.htmlFor = `p-${p.name}`;
    name.title = `${p.name}${p.meaning ? ": " + p.meaning : ""}`;
    top.append(name);
    div.append(top);
    if (p.kind === "option") {
      const sel = document.createElement("select");
      sel.id = `p-${p.name}`;
      for (const o of p.options) sel.add(new Option(o, o, false, o === p.default));
      sel.addEventListener("change", () => { S.values[p.name] = sel.value; refresh(); });
      top.append(sel);
    } else {
      const sc = scaleFor(p);
      const num = document.createElement("input");
      num.type = "number"; num.value = p.default; num.step = "any";
      num.min = p.lo; num.max = p.hi; num.setAttribute("aria-label", `${p.name} value`);
      const rng = document.createElement("input");
      rng.type = "range"; rng.id = `p-${p.name}`; rng.min = 0; rng.max = sc.n; rng.step = 1;
      rng.value = sc.toPos(Number(p.default));
      rng.dataset.param = p.name;
      rng.addEventListener("input", () => {
        const v = sc.toValue(Number(rng.value));
        num.value = v; S.values[p.name] = v; preview();
      });
      rng.addEventListener("change", () => { refresh(); });
      num.addEventListener("change", () => {
        const v = Number(num.value);
        S.values[p.name] = v;               // the server checks the range and says so
        rng.value = Math.min(sc.n, Math.max(0, sc.toPos(v)));
        refresh();
      });
      top.append(num);
      div.append(rng);
    }
    const r = document.createElement("div");
    const shown = typeof p.default === "number" ? Number(p.default.toPrecision(4)) : p.default;
    r.className = "range";
    r.textContent = `${p.meaning ? p.meaning + " · " : ""}${p.name}, default ${shown} · ${p.range}`;
    div.append(r);
    box.append(div);
  }
}

// ---------- the photo ----------
async function upload(file) {
  clearMessage();
  if (!file) return;
  const lim = S.info.limits;
  if (file.size > lim.max_upload_bytes) {
    showError(`The file is too large (${file.size.toLocaleString()} bytes; at most ${lim.max_upload_bytes.toLocaleString()}).`);
    return;
  }
  showInfo(`Uploading ${file.name}…`);
  try {
    const resp = await api(`/api/photo?name=${encodeURIComponent(file.name)}`, {
      method: "POST", body: file, headers: { "Content-Type": file.type || "application/octet-stream" } });
    const ph = await resp.json();
    if (S.photo) fetch(`/api/photo/${S.photo.id}`, { method: "DELETE" }).catch(() => {});
    S.photo = ph;
    if (S.photoURL) URL.revokeObjectURL(S.photoURL);
    S.photoURL = URL.createObjectURL(file);
    const drop = $("drop");
    drop.classList.add("has-photo");
    let thumb = drop.querySelector("img.thumb");
    if (!thumb) { thumb = document.createElement("img"); thumb.className = "thumb"; drop.prepend(thumb); }
    thumb.src = S.photoURL; thumb.alt = ph.name;
    const scaled = (ph.work_width !== ph.width) ? `, worked on at ${ph.work_width}×${ph.work_height}` : "";
    $("photo-info").textContent = `${ph.name}: ${ph.width}×${ph.height}${scaled}`;
    clearMessage();
    for (const id of ["p-go", "c-go"]) $(id).disabled = false;
    refresh();
    if (currentTab() === "compare") compare();
  } catch (e) {
    showError(e.message);
  }
}

function currentTab() { return document.querySelector(".tab.active").dataset.tab; }

// ---------- previews: downscaled while dragging, full size on release ----------
function preview() {
  if (!S.photo) return;
  S.pending = { max_side: PREVIEW_SIDE };
  pump();
}

function refresh() {
  if (!S.photo) return;
  S.pending = { max_side: null };
  pump();
  startSvg();
}

async function pump() {
  if (S.inFlight || !S.pending) return;
  const req = S.pending; S.pending = null; S.inFlight = true;
  const seq = ++S.previewSeq;
  $("raster-frame").classList.add("loading");
  try {
    const body = { photo: S.photo.id, style: S.style, params: S.values };
    if (req.max_side) body.max_side = req.max_side;
    const resp = await postJSON("/api/sketch", body);
    const blob = await resp.blob();
    const img = $("raster");
    if (img.src) URL.revokeObjectURL(img.src);
    img.src = URL.createObjectURL(blob);
    img.classList.add("shown");
    const w = resp.headers.get("X-Sketch-Width"), h = resp.headers.get("X-Sketch-Height");
    const secs = Number(resp.headers.get("X-Sketch-Seconds"));
    $("raster-stats").textContent = `${w}×${h}${req.max_side ? " preview" : ""} · ${(secs * 1000).toFixed(0)} ms`;
    if (!req.max_side) { S.rasterBlob = blob; $("dl-png").disabled = false; }
    if (seq === S.previewSeq) clearMessageIfError();
  } catch (e) {
    showError(e.message);
    if (!req.max_side) { $("dl-png").disabled = true; }
  } finally {
    S.inFlight = false;
    $("raster-frame").classList.remove("loading");
    if (S.pending) pump(); else if (S.rasterBlob === null) $("dl-png").disabled = true;
  }
}
function clearMessageIfError() { if (!$("message").classList.contains("info")) clearMessage(); }

// ---------- SVG (a job on the server) ----------
async function poll(jobId, onProgress) {
  for (;;) {
    const st = await (await api(`/api/jobs/${jobId}`)).json();
    onProgress(st);
    if (st.state === "done") return st;
    if (st.state === "error") throw new Error(st.error || "the job failed");
    if (st.state === "cancelled") throw new Error("cancelled");
    await new Promise((r) => setTimeout(r, 250));
  }
}

function svgQuery(download) {
  const paper = $("paper").value;
  const q = new URLSearchParams({ paper });
  if (paper !== "none") q.set("pen_mm", $("pen").value);
  q.set("ink", $("ink").value);
  if (download) q.set("download", "1");
  return q.toString();
}

async function startSvg() {
  const seq = ++S.svgSeq;
  $("dl-svg").disabled = true;
  $("svg-busy").hidden = false; $("svg-msg").textContent = "queued…";
  try {
    const job = await (await postJSON("/api/jobs/svg", {
      photo: S.photo.id, style: S.style, params: S.values, detail: $("detail").value,
      tone: $("tone").value, hatch_direction: $("hatch-dir").value })).json();
    if (seq !== S.svgSeq) return;
    const st = await poll(job.id, (s) => { if (seq === S.svgSeq) $("svg-msg").textContent = s.message + "…"; });
    if (seq !== S.svgSeq) return;
    S.svgJob = { id: job.id, result: st.result };
    await showSvg();
  } catch (e) {
    if (seq === S.svgSeq) { showError(`SVG: ${e.message}`); $("svg-busy").hidden = true; }
  }
}

async function showSvg() {
  if (!S.svgJob) return;
  const seq = S.svgSeq;
  try {
    const blob = await (await api(`/api/jobs/${S.svgJob.id}/svg?${svgQuery(false)}`)).blob();
    if (seq !== S.svgSeq) return;
    const img = $("svg");
    if (img.src) URL.revokeObjectURL(img.src);
    img.src = URL.createObjectURL(blob);
    img.classList.add("shown");
    const r = S.svgJob.result;
    $("svg-stats").textContent = `${r.paths} paths · ${r.segments} Béziers · ${(blob.size / 1024).toFixed(0)} kB · ${r.seconds} s`;
    $("dl-svg").disabled = false;
  } catch (e) {
    showError(`SVG: ${e.message}`);
  } finally {
    if (seq === S.svgSeq) $("svg-busy").hidden = true;
  }
}

function saveBlob(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob); a.download = name;
  document.body.append(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}
const baseName = () => (S.photo ? S.photo.name.replace(/\.[^.]*$/, "") : "sketch") + `-${S.style}`;

// ---------- paint ----------
async function paint() {
  clearMessage();
  const body = { photo: S.photo.id, strokes: Number($("p-strokes").value), style: $("p-style").value,
    steps: Number($("p-steps").value), size: Number($("p-size").value),
    width: Number($("p-width").value), texture: $("p-texture").value, method: $("p-method").value };
  $("p-go").disabled = true; $("p-cancel").hidden = false;
  $("p-progress").hidden = false; $("p-bar").style.width = "0"; $("p-msg").textContent = "queued…";
  const bar = $("p-bar").parentElement;
  try {
    const job = await (await postJSON("/api/jobs/paint", body)).json();
    S.paintJob = job.id;
    const st = await poll(job.id, (s) => {
      bar.classList.toggle("indeterminate", s.progress === null);
      if (s.progress !== null) $("p-bar").style.width = `${(100 * s.progress).toFixed(1)}%`;
      $("p-msg").textContent = s.state === "queued" ? `queued (${s.queue_position + 1} in line)…` : s.message;
    });
    const base = `/api/jobs/${job.id}`;
    for (const [img, link, file] of [["p-result", "p-dl", "painting.png"], ["p-gif", "p-dl-gif", "process.gif"]]) {
      $(img).src = `${base}/${file}`; $(img).classList.add("shown");
      $(link).href = `${base}/${file}`; $(link).hidden = false;
    }
    $("p-dl-svg").href = `${base}/painting.svg`; $("p-dl-svg").hidden = false;
    const r = st.result;
    $("p-stats").textContent = `${r.strokes} strokes · ${r.steps} steps · ${r.seconds} s` + (r.l1 !== undefined ? ` · L1 ${r.l1}` : "");
    $("p-msg").textContent = "done";
  } catch (e) {
    showError(`Paint: ${e.message}`);
    $("p-progress").hidden = true;
  } finally {
    S.paintJob = null;
    $("p-go").disabled = false; $("p-cancel").hidden = true; bar.classList.remove("indeterminate");
  }
}

// ---------- compare ----------
async function compare() {
  if (!S.photo) return;
  clearMessage();
  const grid = $("view-compare");
  grid.innerHTML = "";
  const tile = (title, sub) => {
    const f = document.createElement("figure");
    const c = document.createElement("figcaption");
    c.textContent = title;
    const s = document.createElement("span"); s.className = "stats"; s.textContent = sub || ""; c.append(s);
    const fr = document.createElement("div"); fr.className = "frame";
    f.append(c, fr); grid.append(f);
    return fr;
  };
  const ph = document.createElement("img");
  ph.src = S.photoURL; ph.className = "shown"; ph.alt = "photo";
  tile("photo", S.photo.name).append(ph);
  const names = [...document.querySelectorAll("#c-styles input:checked")].map((i) => i.value);
  const frames = names.map((n) => { const fr = tile(n, "…"); fr.classList.add("loading"); return [n, fr]; });
  for (const [n, fr] of frames) {   // one at a time: the previews of other users go on
    try {
      const resp = await postJSON("/api/sketch", { photo: S.photo.id, style: n, params: {}, max_side: 512 });
      const img = document.createElement("img");
      img.src = URL.createObjectURL(await resp.blob()); img.className = "shown"; img.alt = n;
      fr.append(img);
      fr.previousSibling.querySelector(".stats").textContent = `${(Number(resp.headers.get("X-Sketch-Seconds")) * 1000).toFixed(0)} ms`;
    } catch (e) {
      const d = document.createElement("div"); d.className = "err"; d.textContent = e.message; fr.append(d);
      fr.previousSibling.querySelector(".stats").textContent = "";
    } finally { fr.classList.remove("loading"); }
  }
}

// ---------- set-up ----------
async function init() {
  try {
    S.info = await (await api("/api/info")).json();
  } catch (e) { showError(`Cannot reach the server: ${e.message}`); return; }
  const sel = $("style");
  // the name alone in the menu (a long description was cut off); the description below it
  for (const st of S.info.styles) {
    const o = new Option(st.name, st.name); o.title = st.description; sel.add(o);
  }
  S.style = S.info.default_style || S.info.styles[0].name;
  sel.value = S.style;
  sel.addEventListener("change", () => { S.style = sel.value; buildControls(); refresh(); });
  for (const d of S.info.details) $("detail").add(new Option(d, d, false, d === "medium"));
  for (const [k, v] of Object.entries(S.info.papers)) $("paper").add(new Option(`${k.toUpperCase()} (${v[0]} × ${v[1]} mm)`, k));
  for (const p of S.info.paint_styles) $("p-style").add(new Option(`${p.name} — ${p.description}`, p.name));
  const lim = S.info.limits;
  $("p-strokes").max = lim.paint_strokes; $("p-steps").max = lim.paint_steps; $("p-size").max = lim.paint_size;
  if (lim.paint_render_width) $("p-width").max = lim.paint_render_width;
  $("limits").textContent = `JPEG, PNG, TIFF, WebP… up to ${(lim.max_upload_bytes / 1048576).toFixed(0)} MB; ` +
    `large photos are worked on at ${lim.work_side} px.`;
  for (const st of S.info.styles) {
    const l = document.createElement("label");
    const cb = document.createElement("input");
    cb.type = "checkbox"; cb.value = st.name; cb.checked = !st.name.startsWith("learned-");
    const small = document.createElement("small"); small.textContent = ` ${st.best_for || ""}`;
    l.append(cb, ` ${st.name}`); l.title = st.description;
    $("c-styles").append(l);
  }
  buildControls();

  // each paint method's usual steps: per level (coarse to fine), of fine-tune, of optimisation
  $("p-method").addEventListener("change", () => {
    $("p-steps").value = { levels: 50, network: 100, optimize: 300 }[$("p-method").value];
  });
  $("detail").addEventListener("change", () => refresh());
  $("tone").addEventListener("change", () => refresh());
  $("hatch-dir").addEventListener("change", () => refresh());
  $("ink").addEventListener("change", () => showSvg());
  $("paper").addEventListener("change", () => {
    $("pen").disabled = $("paper").value === "none";
    $("pen-hint").textContent = $("pen").disabled
      ? "Without a paper size the SVG is in pixels with each line's own width."
      : "The drawing is fitted inside 10 mm margins; every line is drawn with this pen width.";
    showSvg();
  });
  $("pen").addEventListener("change", () => showSvg());
  $("reset").addEventListener("click", () => { buildControls(); refresh(); });
  $("dl-png").addEventListener("click", () => S.rasterBlob && saveBlob(S.rasterBlob, `${baseName()}.png`));
  $("dl-svg").addEventListener("click", async () => {
    try {
      saveBlob(await (await api(`/api/jobs/${S.svgJob.id}/svg?${svgQuery(true)}`)).blob(), `${baseName()}.svg`);
    } catch (e) { showError(`SVG: ${e.message}`); }
  });
  $("p-go").addEventListener("click", paint);
  $("p-cancel").addEventListener("click", () => S.paintJob && fetch(`/api/jobs/${S.paintJob}`, { method: "DELETE" }));
  $("p-style").addEventListener("change", () => {
    $("p-style-desc").textContent = S.info.paint_styles.find((p) => p.name === $("p-style").value).description;
  });
  $("c-go").addEventListener("click", compare);
  $("p-style").dispatchEvent(new Event("change"));

  $("file").addEventListener("change", (e) => upload(e.target.files[0]));
  const drop = $("drop");
  drop.addEventListener("dragover", (e) => { e.preventDefault(); drop.classList.add("over"); });
  drop.addEventListener("dragleave", () => drop.classList.remove("over"));
  drop.addEventListener("drop", (e) => {
    e.preventDefault(); drop.classList.remove("over");
    if (e.dataTransfer.files.length) upload(e.dataTransfer.files[0]);
  });
  for (const t of document.querySelectorAll(".tab")) {
    t.addEventListener("click", () => {
      for (const u of document.querySelectorAll(".tab")) u.classList.toggle("active", u === t);
      for (const c of document.querySelectorAll(".controls")) c.hidden = c.dataset.for !== t.dataset.tab;
      for (const v of ["sketch", "paint", "compare"]) $(`view-${v}`).hidden = v !== t.dataset.tab;
      if (t.dataset.tab === "compare" && S.photo && !$("view-compare").children.length) compare();
    });
  }
  document.body.dataset.ready = "1";
}

init();
