// lightgrasp console: polls /api/state and the camera; plain JS, no build step.
// The start-up URL's ?token= is traded once for an HttpOnly, SameSite=Strict cookie
// (POST /api/login) and dropped from the address bar; every later request carries the
// cookie, never the token.
"use strict";
const $ = (id) => document.getElementById(id);

function showError(msg) {
  const el = $("error");
  el.hidden = !msg;
  el.textContent = msg || "";
}

async function api(path, opts = {}) {
  const r = await fetch(path, { credentials: "same-origin", ...opts });
  let body = null;
  try { body = await r.json(); } catch (e) { body = null; }
  if (!r.ok) {
    const msg = (body && body.detail) ? (typeof body.detail === "string" ? body.detail : JSON.stringify(body.detail)) : r.statusText;
    throw new Error(r.status + ": " + msg);
  }
  return body;
}

async function post(path, data) {
  try {
    const opts = { method: "POST" };
    if (data !== undefined) {
      opts.body = JSON.stringify(data);
      opts.headers = { "Content-Type": "application/json" };
    }
    await api(path, opts);
    showError("");
  } catch (e) {
    showError("refused: " + e.message);
  }
  poll();
}

async function signIn() {
  const params = new URLSearchParams(location.search);
  const token = params.get("token");
  if (token) {
    params.delete("token");
    const rest = params.toString();
    history.replaceState(null, "", location.pathname + (rest ? "?" + rest : "") + location.hash);
    try {
      await api("/api/login", { method: "POST", headers: { Authorization: "Bearer " + token } });
    } catch (e) {
      showError("sign-in refused: " + e.message);
    }
  }
  try {
    const cfg = await api("/api/config");
    $("signin").hidden = cfg.signed_in;
  } catch (e) {
    showError(e.message);
  }
}

function enableRobot() {
  const ok = window.confirm(
    "Enable the robot?\n\nIt moves to its observe pose now and on every pick after this. " +
    "Check that the workspace is clear and the emergency stop is within reach.");
  if (ok) post("/api/enable", { confirm: true });
}

function renderArming(a) {
  const el = $("arming");
  el.textContent = a.state === "armed" ? "armed" : (a.state === "enabling" ? "enabling" : "disarmed");
  el.className = "badge arming " + a.state;
  el.hidden = !a.require_enable;
  $("enable").hidden = !a.require_enable || a.state !== "disarmed";
  $("disarm").hidden = !a.require_enable || a.state !== "armed";
  if (a.error) showError("enable failed: " + a.error);
  return a.state === "armed";
}

function fmtAudit(a) {
  return a.time.slice(11, 23) + " " + a.client.padEnd(21) + " " + a.what + " -> " + a.verdict +
    " " + a.status + (a.why ? " (" + a.why + ")" : "");
}

function esc(s) {
  return String(s ?? "").replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));
}

function fmtEvent(e) {
  const t = e.t_sim !== undefined ? e.t_sim.toFixed(2).padStart(7) : "".padStart(7);
  const skip = new Set(["t_wall", "t_sim", "kind"]);
  const rest = Object.entries(e).filter(([k]) => !skip.has(k))
    .map(([k, v]) => k + "=" + (typeof v === "object" ? JSON.stringify(v) : v)).join(" ");
  return t + "  " + e.kind.padEnd(9) + " " + rest;
}

let lastLog = -1;
let busy = false;

function renderState(s) {
  const st = $("status");
  st.textContent = s.status + (s.halted ? " (" + s.halted + ")" : "");
  st.className = "badge " + s.status;
  $("mode").textContent = s.simulated ? "simulation" : "robot";
  $("state").textContent = s.state || (s.status === "running" ? "starting" : s.status);
  busy = s.status === "running" || s.status === "stopping";
  $("current").textContent = s.current_item ? "picking " + s.current_item +
    (s.pending.length ? " (then " + s.pending.join(", ") + ")" : "") : "";
  const last = s.results.length ? s.results[s.results.length - 1] : null;
  const states = busy ? s.log.filter((e) => e.kind === "state" && e.item === s.current_item).map((e) => e.state)
                      : (last ? last.states : []);
  $("states").innerHTML = states.map((x, i) => `<li class="${i === states.length - 1 ? "last" : ""}">${esc(x)}</li>`).join("");
  $("picks").querySelector("tbody").innerHTML = s.results.slice().reverse().map((r) =>
    `<tr><td>${esc(r.item)}</td><td class="${r.outcome === "delivered" && r.delivered !== false ? "outcome-delivered" : "outcome-bad"}">${esc(r.outcome)}${r.delivered === false && r.outcome === "delivered" ? " (not in zone)" : ""}</td><td>${esc(r.reason)}</td></tr>`).join("");
  if (s.log_total !== lastLog) {
    lastLog = s.log_total;
    const pre = $("log");
    pre.textContent = s.log.map(fmtEvent).join("\n");
    pre.scrollTop = pre.scrollHeight;
  }
  if (s.error) showError(s.error);
  const armed = renderArming(s.arming);
  $("audit").textContent = s.audit.map(fmtAudit).join("\n");
  $("stop").disabled = false;
  $("reset").disabled = !s.simulated || busy;
  $("order-go").disabled = busy || s.status !== "idle" || !armed;
  return armed;
}

let lastItems = "";
function renderItems(items, canPick) {
  // re-render only on change: replacing the buttons under the pointer would eat clicks
  const key = JSON.stringify([items, canPick]);
  if (key === lastItems) return;
  lastItems = key;
  $("items").innerHTML = items.map((it) => {
    const where = it.delivered ? "delivered" : (it.on_shelf === false ? "not on shelf" : (it.on_shelf ? "on shelf" : ""));
    const cls = it.delivered ? "delivered" : (it.on_shelf === false ? "gone" : "");
    return `<li class="${cls}"><button data-item="${esc(it.name)}" ${canPick && it.on_shelf !== false ? "" : "disabled"}>` +
      `${esc(it.name)} <span class="where">${where}</span></button></li>`;
  }).join("");
}

let nearTime = null;
async function poll() {
  try {
    const s = await api("/api/state");
    const armed = renderState(s);
    renderItems(await api("/api/items"), s.status === "idle" && armed);
    const last = s.results.length ? s.results.length : 0;
    if (last && nearTime !== last) {
      nearTime = last;
      const img = $("near");
      img.src = "/api/near.jpg?n=" + last;
      img.hidden = false;
      $("near-none").hidden = true;
    }
  } catch (e) {
    showError(e.message);
  }
}

function refreshCamera() {
  const img = $("camera");
  const next = new Image();
  const src = "/api/camera.jpg?t=" + Date.now();
  next.onload = () => {
    img.src = src;
    img.dataset.loaded = String(Date.now());
    $("frame-time").textContent = new Date().toLocaleTimeString();
    setTimeout(refreshCamera, 700);
  };
  next.onerror = () => setTimeout(refreshCamera, 1500);
  next.src = src;
}

function fmt(v, d = 1) { return v === null || v === undefined ? "-" : Number(v).toFixed(d); }

async function loadResults() {
  try {
    const runs = await api("/api/results");
    if (!runs.length) { $("results").innerHTML = '<p class="muted">no runs/*/results.json yet</p>'; return; }
    $("results").innerHTML = runs.map((r) => {
      const rows = r.levels.map((l) =>
        `<tr><td>Level ${l.level}</td><td class="num">${l.successes}/${l.attempts}</td><td class="num">${fmt(100 * l.success_rate, 0)} %${l.success_ci95 ? ` (95% CI ${fmt(100 * l.success_ci95[0], 0)}-${fmt(100 * l.success_ci95[1], 0)} %)` : ""}</td>` +
        `<td class="num">${fmt(l.exec_ms_mean)}</td><td class="num">${fmt(l.exec_ms_p90)}</td></tr>` +
        l.items.map((i) => `<tr class="muted"><td>&nbsp;&nbsp;${esc(i.item)}</td><td class="num">${i.successes}/${i.attempts}</td><td></td><td class="num">${fmt(i.exec_ms)}</td><td></td></tr>`).join("")).join("");
      const plot = r.has_plot ? `<img src="/api/results/${encodeURIComponent(r.run)}/results.png" alt="results plot of ${esc(r.run)}">` : "";
      return `<div class="run"><div><h3>${esc(r.run)}</h3><p class="muted">perception ${esc(r.perception)}, seed ${esc(r.seed)}, ${esc(r.started)}<br><code>${esc(r.command)}</code></p>` +
        `<table><thead><tr><th></th><th class="num">success</th><th class="num">rate</th><th class="num">exec mean (ms)</th><th class="num">p90 (ms)</th></tr></thead><tbody>${rows}</tbody></table></div><div>${plot}</div></div>`;
    }).join("");
  } catch (e) {
    $("results").innerHTML = `<p class="muted">${esc(e.message)}</p>`;
  }
}

$("items").addEventListener("click", (ev) => {
  const b = ev.target.closest("button[data-item]");
  if (b) post("/api/pick/" + encodeURIComponent(b.dataset.item));
});
$("order-go").addEventListener("click", () => {
  const items = $("order").value.split(",").map((x) => x.trim()).filter(Boolean);
  post("/api/order", { items });
});
$("stop").addEventListener("click", () => post("/api/stop"));
$("reset").addEventListener("click", () => post("/api/reset"));
$("enable").addEventListener("click", enableRobot);
$("disarm").addEventListener("click", () => post("/api/disarm"));

signIn().then(() => {
  poll();
  setInterval(poll, 400);
  refreshCamera();
  loadResults();
});
