// The teaching page: state by fetch + JSON, every text shown with textContent (never as HTML).
"use strict";

const token = document.querySelector('meta[name="teach-token"]').content;
const [maxCharacters, maxUtterances] = document
  .querySelector('meta[name="teach-limits"]').content.split(" ").map(Number);
const KEYS = { "+": 1, "=": 1, ArrowUp: 1, "0": 0, ArrowRight: 0, "-": -1, ArrowDown: -1 };
const MOTIONS = {
  pick_up: "picked up", grasp: "grasped", shake: "shook", clean_up: "cleaned up",
};
const SVG = "http://www.w3.org/2000/svg";

let said = [];
let busy = false;
let lastStep = false;
let shown = null; // the step on the page: {episode, step}

const $ = (id) => document.getElementById(id);

function text(id, value) {
  $(id).textContent = value;
}

function message(value, error = false) {
  text("message", value);
  $("message").classList.toggle("error", error);
}

function showUtterances() {
  const list = $("utterances");
  list.replaceChildren();
  said.forEach((utterance, i) => {
    const item = document.createElement("li");
    const words = document.createElement("span");
    words.textContent = utterance;
    const remove = document.createElement("button");
    remove.type = "button";
    remove.textContent = "×";
    remove.title = "remove";
    remove.addEventListener("click", () => { said.splice(i, 1); showUtterances(); });
    item.append(words, remove);
    list.append(item);
  });
}

function addUtterance() {
  const box = $("utterance");
  const utterance = box.value.trim();
  if (!utterance) return true;
  if (utterance.length > maxCharacters) {
    message(`an utterance may have at most ${maxCharacters} characters`, true);
    return false;
  }
  if (said.length >= maxUtterances) {
    message(`at most ${maxUtterances} utterances per step`, true);
    return false;
  }
  said.push(utterance);
  box.value = "";
  showUtterances();
  return true;
}

function plot(rewards, questions) {
  const svg = $("plot");
  svg.replaceChildren();
  const width = 320, height = 120, base = 58, left = 24;
  const top = Math.max(1, ...rewards.map(Math.abs));
  const step = Math.min(40, (width - left - 4) / Math.max(rewards.length, 1));
  const axis = document.createElementNS(SVG, "line");
  Object.entries({ x1: left, x2: width, y1: base, y2: base }).forEach(([k, v]) => axis.setAttribute(k, v));
  svg.append(axis);
  const scale = (height / 2 - 16) / top;
  const label = (x, y, value, anchor = "middle") => {
    const t = document.createElementNS(SVG, "text");
    t.setAttribute("x", x);
    t.setAttribute("y", y);
    t.setAttribute("text-anchor", anchor);
    t.textContent = value;
    svg.append(t);
  };
  label(left - 3, base - top * scale + 3, `+${top}`, "end");
  label(left - 3, base + top * scale + 3, `−${top}`, "end");
  rewards.forEach((reward, i) => {
    const bar = document.createElementNS(SVG, "rect");
    const h = Math.abs(reward) * scale;
    bar.setAttribute("x", left + i * step + 2);
    bar.setAttribute("width", step - 4);
    bar.setAttribute("y", reward >= 0 ? base - h : base);
    bar.setAttribute("height", Math.max(h, 0.5));
    bar.setAttribute("class", reward < 0 ? "bar negative" : "bar");
    const title = document.createElementNS(SVG, "title");
    title.textContent = `episode ${i + 1}: reward ${reward}, ${questions[i]} questions`;
    bar.append(title);
    svg.append(bar);
    label(left + i * step + step / 2, height - 4, `${i + 1}`);
  });
  if (!rewards.length) label(width / 2, base - 6, "no episode learnt yet");
}

function report(last) {
  $("report").hidden = !last;
  $("report-none").hidden = Boolean(last);
  if (!last) return;
  text("report-sentence", last.sentence ?? "(no sentence yet)");
  text("report-confidence",
    last.confidence == null ? "" : `confidence ${last.confidence.toFixed(2)}`);
  const unknown = last.unknown_words.length ? `; words it did not know: ${last.unknown_words.join(", ")}` : "";
  text("report-counts",
    `episode ${last.episode}: reward ${last.reward}, ` +
    `${last.questions} question${last.questions === 1 ? "" : "s"} asked, ` +
    `learnt in ${last.learn_s.toFixed(2)} s${unknown}`);
  const rows = last.desk.map((toy) => {
    const row = document.createElement("tr");
    [toy.position, `category ${toy.category}`, toy.probability.toFixed(2), toy.word ?? "—"]
      .forEach((value) => {
        const cell = document.createElement("td");
        cell.textContent = value;
        row.append(cell);
      });
    return row;
  });
  $("desk").replaceChildren(...rows);
}

function show(state) {
  text("where", `episode ${state.episode} · step ${state.step} / ${state.steps_per_episode}`);
  $("progress").max = state.steps_per_episode;
  $("progress").value = state.step - 1;
  text("episode-reward", `reward so far ${state.episode_reward}`);
  if (state.image) $("camera").src = state.image;
  const verb = MOTIONS[state.motion] ?? state.motion;
  text("did", state.holding
    ? `It ${verb} the toy it holds: ${state.object_id}, outlined where it picked it up.`
    : `It ${verb} ${state.object_id} from the desk (outlined).`);
  $("question").hidden = !state.question;
  text("question", state.question ? `The robot asks: ${state.question}` : "");
  text("sentence", state.sentence ?? "(it knows no words yet)");
  $("confidence").value = state.confidence ?? 0;
  text("confidence-value", state.confidence == null ? "" : state.confidence.toFixed(2));
  lastStep = state.step === state.steps_per_episode;
  shown = { episode: state.episode, step: state.step };
  plot(state.episode_rewards, state.questions);
  report(state.report);
  if (state.question) $("utterance").focus();
}

function setBusy(value) {
  busy = value;
  document.querySelectorAll(".reward").forEach((b) => { b.disabled = value; });
}

async function send(reward) {
  if (busy || !addUtterance()) return;
  setBusy(true);
  message(lastStep ? "the robot is learning…" : "");
  try {
    const response = await fetch("/api/answer", {
      method: "POST",
      headers: { "Content-Type": "application/json", "X-Teach-Token": token },
      body: JSON.stringify({ reward, utterances: said, ...shown }),
    });
    const body = await response.json();
    if (!response.ok) {
      message(body.error ?? `the server answered ${response.status}`, true);
      if (response.status === 409) refresh();
      return;
    }
    said = [];
    showUtterances();
    const notes = [`step ${body.recorded.step} of episode ${body.recorded.episode} recorded`];
    if (body.unknown.length) notes.push(`words it does not know (left out): ${body.unknown.join(", ")}`);
    if (body.report) notes.push(`it learnt episode ${body.report.episode}`);
    message(notes.join("; "));
    show(body.state);
  } catch (error) {
    message(`could not reach the robot: ${error}`, true);
  } finally {
    setBusy(false);
  }
}

document.querySelectorAll(".reward").forEach((button) => {
  button.addEventListener("click", () => send(Number(button.dataset.reward)));
});
$("say").addEventListener("submit", (event) => {
  event.preventDefault();
  addUtterance();
});
document.addEventListener("keydown", (event) => {
  if (event.target === $("utterance")) {
    if (event.key === "Escape") $("utterance").blur();
    return;
  }
  if (event.key in KEYS && !event.ctrlKey && !event.metaKey && !event.altKey) {
    event.preventDefault();
    send(KEYS[event.key]);
  }
});

function refresh() {
  fetch("/api/state")
    .then((response) => response.json())
    .then(show)
    .catch((error) => message(`could not reach the robot: ${error}`, true));
}

refresh();
