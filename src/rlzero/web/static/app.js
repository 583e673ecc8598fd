// The page's only script: fills the domain and task choices, sends a prompt or a video, shows the answer.
"use strict";

const $ = (id) => document.getElementById(id);
let limits = { max_upload_mb: 50 };
let domains = [];

function showError(message) {
  $("error").textContent = message;
  $("error").hidden = false;
}

function setBusy(text) {
  $("status").textContent = text;
  for (const id of ["prompt-go", "video-go"]) $(id).disabled = Boolean(text);
}

function fillTasks() {
  const domain = domains.find((d) => d.name === $("domain").value);
  const select = $("task");
  select.replaceChildren(new Option("(none)", ""));
  for (const task of domain ? domain.tasks : []) select.add(new Option(task, task));
  if (domain && domain.tasks.length) select.value = domain.tasks[0];
  const pose = Boolean(domain && domain.encoders.includes("pose"));  // a person's video: the stickman only
  $("person-label").hidden = !pose;
  if (!pose) $("person").checked = false;
}

async function loadDomains() {
  const answer = await (await fetch("/api/domains")).json();
  limits = answer;
  domains = answer.domains;
  for (const d of domains) $("domain").add(new Option(d.name, d.name));
  fillTasks();
}

function showResult(r) {
  const retrieved = r.prompt && r.prompt.route !== "imagine";
  $("query-caption").textContent = retrieved ? `Clips captioned "${r.prompt.nearest_captions[0][0]}"`
    : r.files.imagined ? "Imagined" : "Query";
  $("query-video").src = r.files.imagined || r.files.query;
  $("projected-video").src = r.files.projected || "";
  $("behaviour-video").src = r.files.behaviour;
  $("projection-image").hidden = !r.files.projection;
  $("projection-image").src = r.files.projection || "";
  $("z-link").href = r.files.z;
  $("summary-link").href = r.files.summary;
  const rows = Object.entries(r.timings_s).map(([stage, s]) => {
    const tr = document.createElement("tr");
    tr.dataset.stage = stage;
    tr.append(Object.assign(document.createElement("td"), { textContent: stage.replace("_", " ") }),
              Object.assign(document.createElement("td"), { textContent: (1000 * s).toFixed(0) }));
    return tr;
  });
  $("timings").tBodies[0].replaceChildren(...rows);
  $("return").textContent = r.return === null ? "(no task chosen)" : `${r.return.toFixed(1)} on ${r.task}`;
  $("latency").textContent = `${(1000 * r.policy_latency_s).toFixed(0)} ms (video to policy)` +
    (r.load_artefacts_s ? `, after ${(r.load_artefacts_s).toFixed(1)} s loading ${r.domain}` : "");
  $("similarity").textContent = r.similarity.mean.toFixed(3);
  $("distinct").textContent = `${r.distinct_states} of ${r.frames} frames`;
  $("warnings").textContent = r.warnings.join("\n");
  $("warnings").hidden = r.warnings.length === 0;
  $("results").hidden = false;
}

function requestId() {  // named here so the page can ask for the request's progress while it waits
  const bytes = crypto.getRandomValues(new Uint8Array(6));
  return Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("");
}

async function send(busyText, url, init) {
  $("error").hidden = true;
  $("results").hidden = true;  // never leave an earlier answer beside a new request's error
  setBusy(busyText);
  const start = performance.now();
  const id = requestId();
  let stage = "";
  const tick = setInterval(async () => {
    $("status").textContent = `${busyText} ${((performance.now() - start) / 1000).toFixed(0)} s` +
      (stage ? ` (${stage})` : "");
    const progress = await fetch(`/api/progress/${id}`).then((r) => (r.ok ? r.json() : null)).catch(() => null);
    if (progress) stage = progress.stage + (progress.ahead ? `, ${progress.ahead} ahead` : "");
  }, 500);
  try {
    const response = await fetch(url + (url.includes("?") ? "&" : "?") + `request_id=${id}`, init);
    const answer = await response.json().catch(() => ({ error: `the server answered ${response.status}` }));
    if (!response.ok) showError(answer.error || `the server answered ${response.status}`);
    else showResult(answer);
  } catch (err) {
    showError(`the request failed: ${err.message}`);
  } finally {
    clearInterval(tick);
    setBusy("");
  }
}

function query() {
  const q = new URLSearchParams({ domain: $("domain").value });
  if ($("task").value) q.set("task", $("task").value);
  return q;
}

$("domain").addEventListener("change", fillTasks);

$("prompt-form").addEventListener("submit", (event) => {
  event.preventDefault();
  send("imagining, projecting and imitating…", "/api/prompt", {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ domain: $("domain").value, prompt: $("prompt").value, task: $("task").value || null }),
  });
});

$("video-form").addEventListener("submit", (event) => {
  event.preventDefault();
  const file = $("video-file").files[0];
  if (!file) return showError("choose a video file first");
  if (file.size > limits.max_upload_mb * 1e6) {
    return showError(`${file.name} is ${(file.size / 1e6).toFixed(1)} MB; this server accepts videos up to ` +
                     `${limits.max_upload_mb} MB`);
  }
  const q = query();
  q.set("filename", file.name);
  if ($("person").checked) q.set("encoder", "pose");
  send("projecting and imitating…", `/api/video?${q}`, {
    method: "POST",
    headers: { "Content-Type": file.type || "application/octet-stream" },
    body: file,
  });
});

loadDomains().catch((err) => showError(`cannot reach the server: ${err.message}`));
