// The host's GUI: a websocket to the host node, the panels, the live plots and the bag view.
"use strict";

const LIVE_WINDOW_S = 10;
const MAX_POINTS = 5000;
const LEVELS = ["OK", "WARN", "ERROR", "STALE"];

const S = {
  ws: null, nextId: 1, pending: new Map(),
  boards: {}, specs: {}, sequencer: {}, diagnostics: {}, sequences: [], services: [],
  series: {}, host: {}, activeTab: null, dirty: {}, refused: {}, plotsDirty: false,
  checkTimer: null, checkSeq: 0,
};

const $ = (sel) => document.querySelector(sel);
const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));

function fmtValue(v) {
  if (typeof v === "boolean") return v ? "true" : "false";
  if (Array.isArray(v)) return JSON.stringify(v).replace(/,/g, ", ");
  if (v === null || v === undefined) return "";
  return String(v);
}

// -- connection ---------------------------------------------------------------------------
function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  S.ws = ws;
  ws.onopen = () => { $("#conn").textContent = "connected"; $("#conn").className = "ok"; };
  ws.onclose = () => {
    $("#conn").textContent = "disconnected"; $("#conn").className = "bad";
    for (const [, p] of S.pending) p({ ok: false, reason: "the connection to the host closed" });
    S.pending.clear();
    setTimeout(connect, 1000);
  };
  ws.onmessage = (e) => onEvent(JSON.parse(e.data));
}

function request(op, body) {
  return new Promise((resolve) => {
    if (!S.ws || S.ws.readyState !== WebSocket.OPEN) {
      resolve({ ok: false, reason: "not connected to the host", message: "not connected to the host" });
      return;
    }
    const id = S.nextId++;
    S.pending.set(id, resolve);
    S.ws.send(JSON.stringify({ id, op, ...body }));
  });
}

function onEvent(ev) {
  switch (ev.type) {
    case "snapshot":
      S.boards = ev.boards; S.specs = ev.specs; S.sequencer = ev.sequencer;
      S.diagnostics = ev.diagnostics; S.sequences = ev.sequences; S.services = ev.services || [];
      S.host = ev.host || {}; S.series = ev.series || {};
      renderAll(); runCheck(); break;
    case "reply": {
      const p = S.pending.get(ev.id);
      if (p) { S.pending.delete(ev.id); p(ev); }
      break;
    }
    case "board": {
      const b = S.boards[ev.node] || (S.boards[ev.node] = { values: {} });
      for (const k of ["schema", "present", "error"]) if (k in ev) b[k] = ev[k];
      if (ev.values) Object.assign(b.values, ev.values);
      renderTabs(); renderParams(); renderNodes();
      if (ev.node === seqNode()) runCheck();
      break;
    }
    case "param": {
      const b = S.boards[ev.node] || (S.boards[ev.node] = { values: {} });
      b.values[ev.name] = ev.value;
      updateField(ev.node, ev.name);
      if (ev.node === seqNode()) runCheck();
      break;
    }
    case "sequencer": S.sequencer = ev.status; renderSequencer(); break;
    case "diagnostic": S.diagnostics[ev.name] = ev; renderDiagnostics(); break;
    case "samples": {
      const s = S.series[ev.series] || (S.series[ev.series] = { labels: ev.labels, t: [], v: [] });
      s.labels = ev.labels;
      if (ev.t.length && s.t.length && ev.t[0] < s.t[s.t.length - 1]) { s.t = []; s.v = []; }
      s.t.push(...ev.t); s.v.push(...ev.v);
      if (s.t.length > MAX_POINTS) { s.t.splice(0, s.t.length - MAX_POINTS); s.v.splice(0, s.v.length - MAX_POINTS); }
      S.plotsDirty = true;
      $("#simtime").textContent = s.t[s.t.length - 1].toFixed(3);
      break;
    }
    case "host": Object.assign(S.host, ev.host); renderHost(); break;
  }
}

function seqNode() { return S.host.sequencer || "/sequencer"; }

// -- rendering ----------------------------------------------------------------------------
function renderAll() {
  renderHost(); renderTabs(); renderParams(); renderSequencer(); renderDiagnostics();
  renderNodes(); renderSequences(); S.plotsDirty = true;
}

function renderHost() {
  $("#hostinfo").textContent = S.host.node ? `node /${S.host.node}` : "";
}

function renderSequences() {
  const sel = $("#seq-select");
  const cur = (S.boards[seqNode()] || { values: {} }).values.sequence;
  sel.innerHTML = S.sequences.map((n) => `<option${n === cur ? " selected" : ""}>${esc(n)}</option>`).join("");
}

function renderTabs() {
  const nodes = Object.keys(S.boards);
  if (!S.activeTab || !(S.activeTab in S.boards)) S.activeTab = nodes.includes(seqNode()) ? seqNode() : nodes[0];
  $("#tabs").innerHTML = nodes.map((n) => {
    const b = S.boards[n];
    const cls = [n === S.activeTab ? "active" : "", b.present === false ? "absent" : ""].join(" ");
    return `<button class="tab ${cls}" data-node="${esc(n)}">${esc(n)}</button>`;
  }).join("");
}

function specsOf(node) {
  const b = S.boards[node];
  return (b && b.schema && S.specs[b.schema]) || [];
}

function rangeText(sp) {
  const parts = [];
  if (sp.min !== null && sp.min !== undefined) parts.push(`≥ ${sp.min}`);
  if (sp.max !== null && sp.max !== undefined) parts.push(`≤ ${sp.max}`);
  if (sp.length) parts.push(`${sp.length} values`);
  if (sp.choices && sp.choices.length) parts.push(sp.choices.join(" | "));
  return parts.join(", ");
}

function fieldHtml(node, name, sp, value) {
  const key = `${node}:${name}`;
  const text = key in (S.dirty[node] || {}) ? S.dirty[node][key] : fmtValue(value);
  const ro = sp && sp.read_only ? " disabled" : "";
  const data = `data-node="${esc(node)}" data-name="${esc(name)}"`;
  if (sp && (sp.type === "bool" || (sp.choices && sp.choices.length))) {
    const opts = sp.type === "bool" ? ["true", "false"] : sp.choices;
    return `<select ${data}${ro}>${opts.map((o) => `<option${o === text ? " selected" : ""}>${esc(o)}</option>`).join("")}</select>`;
  }
  const dirty = key in (S.dirty[node] || {}) ? " dirty" : "";
  return `<input class="${dirty}" ${data} value="${esc(text)}"${ro} spellcheck="false">`;
}

function renderParams() {
  const node = S.activeTab;
  const tbody = $("#param-table tbody");
  if (!node) { tbody.innerHTML = ""; return; }
  const b = S.boards[node];
  const specs = specsOf(node);
  const known = new Set(specs.map((s) => s.name));
  const rows = specs.filter((sp) => sp.name in b.values || !b.present)
    .map((sp) => [sp.name, sp, b.values[sp.name]]);
  for (const n of Object.keys(b.values).sort()) if (!known.has(n)) rows.push([n, null, b.values[n]]);
  tbody.innerHTML = rows.map(([name, sp, value]) => {
    const key = `${node}:${name}`;
    const reason = S.refused[key];
    return `<tr class="${reason ? "refused" : ""}" data-row="${esc(key)}">` +
      `<td class="name">${esc(name)}${sp && sp.read_only ? " 🔒" : ""}</td>` +
      `<td>${fieldHtml(node, name, sp, value)}<div class="reason" data-msg-for="${esc(key)}">${esc(reason || "")}</div></td>` +
      `<td>${esc(sp ? sp.units : "")}</td><td>${esc(sp ? rangeText(sp) : "")}</td>` +
      `<td class="desc">${esc(sp ? sp.description : "")}</td></tr>`;
  }).join("");
  if (!b.present && rows.length === 0) tbody.innerHTML = `<tr><td colspan="5">${esc(node)} is not in the graph</td></tr>`;
}

function fieldOf(node, name) {
  return document.querySelector(`[data-node="${CSS.escape(node)}"][data-name="${CSS.escape(name)}"]`);
}

function updateField(node, name) {
  const el = fieldOf(node, name);
  if (!el) { if (node === S.activeTab) renderParams(); return; }
  const key = `${node}:${name}`;
  if (key in (S.dirty[node] || {}) || document.activeElement === el) return;
  el.value = fmtValue(S.boards[node].values[name]);
  if (node === seqNode() && name === "sequence") renderSequences();
}

function renderSequencer() {
  const st = S.sequencer || {};
  const set = (id, v) => { $(id).textContent = v === undefined || v === "" ? "–" : v; };
  set("#seq-state", st.state); set("#seq-step", st.step); set("#seq-elapsed", st.elapsed);
  set("#seq-controller", st.controller); set("#seq-forces", st.fixel_forces);
  set("#seq-outcome", st.outcome); set("#seq-reason", st.reason); set("#seq-safety", st.safety);
  $("#seq-outcome").className = st.outcome === "converged" ? "ok" : st.outcome ? "bad" : "";
}

function renderDiagnostics() {
  const rows = Object.values(S.diagnostics).sort((a, b) => a.name.localeCompare(b.name));
  $("#diagnostics tbody").innerHTML = rows.map((d) => {
    const cls = d.level === 0 ? "ok" : d.level === 1 ? "warn" : "bad";
    return `<tr data-status="${esc(d.name)}"><td>${esc(d.name)}</td><td class="${cls}">${LEVELS[d.level] || d.level}</td><td>${esc(d.message)}</td></tr>`;
  }).join("");
  const jr3 = rows.find((d) => d.name.includes("jr3"));
  if (jr3) {
    $("#jr3-status").textContent = `${LEVELS[jr3.level] || jr3.level}: ${jr3.message}`;
    $("#jr3-status").className = jr3.level === 0 ? "ok" : jr3.level === 1 ? "warn" : "bad";
  }
}

function renderNodes() {
  $("#nodes tbody").innerHTML = Object.entries(S.boards).map(([n, b]) =>
    `<tr data-board="${esc(n)}"><td>${esc(n)}</td><td class="${b.present ? "ok" : "bad"}">${b.present ? "yes" : "no: lost or not started"}</td></tr>`).join("");
}

function renderMargin(m, seq) {
  if (seq !== S.checkSeq) return; // a newer check is under way
  const verdict = $("#margin-verdict");
  verdict.textContent = m.ok ? `accepted by the sequencer's check (${m.controller})` : `refused: ${m.reason}`;
  verdict.className = m.ok ? "ok" : "bad";
  $("#margin tbody").innerHTML = (m.checks || []).map((c) => {
    const frac = c.limit ? Math.max(0, Math.min(1, c.value / c.limit)) : 0;
    const bar = c.limit ? `<span class="bar${c.passed ? "" : " over"}"><span style="width:${(100 * frac).toFixed(0)}%"></span></span>` : "";
    const num = (x) => (x === null || x === undefined ? "–" : Number(x).toPrecision(3));
    return `<tr class="${c.passed ? "" : "bad"}"><td>${esc(c.name)}</td><td>${num(c.value)}</td><td>${num(c.limit)}</td><td>${num(c.margin)}</td><td>${bar}</td></tr>`;
  }).join("");
  $("#margin-scale").textContent = m.max_scale === null || m.max_scale === undefined ? "–" : `${Number(m.max_scale).toPrecision(3)}×`;
}

function runCheck() {
  clearTimeout(S.checkTimer);
  S.checkTimer = setTimeout(async () => {
    const seq = ++S.checkSeq;
    const edits = {};
    for (const [key, text] of Object.entries(S.dirty[seqNode()] || {})) edits[key.split(":").pop()] = text;
    const r = await request("check", { edits });
    if (r.margin) renderMargin(r.margin, seq);
  }, 60);
}

// -- plots --------------------------------------------------------------------------------
function drawLive() {
  if (S.plotsDirty) {
    S.plotsDirty = false;
    drawPlot($("#plot-joints"), S.series.joints, { window: LIVE_WINDOW_S });
    drawPlot($("#plot-wrench"), S.series.wrench, { window: LIVE_WINDOW_S });
    drawPlot($("#plot-fixels"), S.series.fixels, { window: LIVE_WINDOW_S });
  }
  setTimeout(() => requestAnimationFrame(drawLive), 100);
}

async function refreshBags() {
  const r = await fetch("/api/bags").then((x) => x.json());
  $("#bag-select").innerHTML = r.bags.map((b) => `<option value="${esc(b.path)}">${esc(b.path)}</option>`).join("");
  if (!r.bags.length) $("#bag-info").textContent = `no bags under ${r.root}`;
}

async function showBag() {
  const path = $("#bag-select").value;
  if (!path) return;
  $("#bag-info").textContent = "reading…";
  const r = await fetch(`/api/bag?path=${encodeURIComponent(path)}`).then((x) => x.json());
  if (r.error) { $("#bag-info").textContent = r.error; $("#bag-info").className = "bad"; return; }
  const s = r.series;
  drawPlot($("#bag-joints"), s.joints, {});
  drawPlot($("#bag-wrench"), s.wrench, {});
  drawPlot($("#bag-contact"), s.contact, {});
  const end = r.status.filter((x) => x.outcome).pop();
  $("#bag-info").className = "";
  $("#bag-info").textContent = end ? `${path}: ${end.outcome} at ${end.t.toFixed(2)} s` : `${path}: no outcome recorded`;
}

// -- actions ------------------------------------------------------------------------------
async function commit(el) {
  const node = el.dataset.node, name = el.dataset.name, key = `${node}:${name}`;
  const text = el.value;
  const r = await request("set", { node, name, text });
  if (S.dirty[node]) delete S.dirty[node][key];
  if (r.ok) {
    delete S.refused[key];
  } else {
    S.refused[key] = r.reason || "refused";
  }
  el.classList.remove("dirty");
  const row = document.querySelector(`[data-row="${CSS.escape(key)}"]`);
  if (row) row.className = r.ok ? "" : "refused";
  const msg = document.querySelector(`[data-msg-for="${CSS.escape(key)}"]`);
  if (msg) msg.textContent = r.ok ? "" : S.refused[key];
  const current = (S.boards[node] || { values: {} }).values[name];
  if (!r.ok || document.activeElement !== el) el.value = fmtValue(current);
  if (node === seqNode()) runCheck();
}

async function callService(service, out) {
  const r = await request("call", { service });
  out.textContent = `${service}: ${r.ok ? "" : "refused: "}${r.message || r.reason || ""}`;
  out.className = `msg ${r.ok ? "ok" : "bad"}`;
  return r;
}

function wire() {
  document.addEventListener("click", (e) => {
    const tab = e.target.closest("button.tab");
    if (tab) { S.activeTab = tab.dataset.node; renderTabs(); renderParams(); }
  });
  const table = $("#param-table");
  table.addEventListener("input", (e) => {
    const el = e.target;
    if (!el.dataset.node || el.tagName === "SELECT") return;
    (S.dirty[el.dataset.node] || (S.dirty[el.dataset.node] = {}))[`${el.dataset.node}:${el.dataset.name}`] = el.value;
    el.classList.add("dirty");
    if (el.dataset.node === seqNode()) runCheck();
  });
  table.addEventListener("keydown", (e) => { if (e.key === "Enter" && e.target.dataset.node) commit(e.target); });
  table.addEventListener("change", (e) => { if (e.target.dataset.node) commit(e.target); });
  for (const btn of document.querySelectorAll("#sequence button[data-service]")) {
    btn.addEventListener("click", async () => {
      const out = $("#seq-message");
      if (btn.dataset.service === "reset_safety") {
        for (const s of S.services.filter((x) => x.endsWith("/reset_safety"))) await callService(s, out);
      } else {
        await callService(`${seqNode()}/${btn.dataset.service}`, out);
      }
    });
  }
  $("#btn-load").addEventListener("click", async () => {
    const r = await request("set", { node: seqNode(), name: "sequence", text: $("#seq-select").value });
    $("#seq-message").textContent = r.ok ? `sequence ${$("#seq-select").value} loaded` : `load refused: ${r.reason}`;
    $("#seq-message").className = `msg ${r.ok ? "ok" : "bad"}`;
  });
  $("#btn-calibrate").addEventListener("click", () => {
    const svc = S.services.find((x) => x.endsWith("/calibrate"));
    if (svc) callService(svc, $("#jr3-message"));
  });
  $("#btn-bag-refresh").addEventListener("click", refreshBags);
  $("#btn-bag-load").addEventListener("click", showBag);
}

wire();
connect();
refreshBags();
drawLive();
