// The pictures of a run, drawn in SVG from the run JSON with the colours and layout of
// `rlscript run --plot` (src/render/svg): a viridis heat map of the state values with the
// greedy arrows, tiles marked as there, and the learning curves in the Okabe-Ito palette
// with the optimum as a dashed line.

const NS = 'http://www.w3.org/2000/svg';
const WALL = 'rgb(48,48,48)';
const TERMINAL = 'rgb(242,242,242)';
const GOAL = 'rgb(0,140,70)';
const HOLE = 'rgb(200,30,30)';
const NO_VALUE = 'rgb(190,190,190)';
export const PALETTE = ['rgb(0,114,178)', 'rgb(213,94,0)', 'rgb(0,158,115)', 'rgb(204,121,167)',
  'rgb(230,159,0)', 'rgb(86,180,233)', 'rgb(0,0,0)', 'rgb(240,228,66)'];
const VIRIDIS = [[68, 1, 84], [70, 50, 127], [54, 92, 141], [39, 127, 143], [31, 162, 136],
  [74, 194, 110], [160, 219, 57], [254, 232, 37]];
const GLYPHS = { up: '↑', right: '→', down: '↓', left: '←', 'up-right': '↗', 'up-left': '↖',
  'down-right': '↘', 'down-left': '↙', stay: '•', exit: '⏏' };

function el(name, attrs = {}, text) {
  const node = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text !== undefined) node.textContent = text;
  return node;
}

const hasValue = (kind) => !['wall', 'goal', 'hole', 'cliff'].includes(kind);

function heat(x, lo, hi) {
  const t = hi > lo ? (x - lo) / (hi - lo) : 0.5;
  const scaled = Math.min(Math.max(t, 0), 1) * 7;
  const i = Math.min(Math.floor(scaled), 6);
  const f = scaled - i;
  const mix = (k) => Math.round(VIRIDIS[i][k] + (VIRIDIS[i + 1][k] - VIRIDIS[i][k]) * f);
  return [mix(0), mix(1), mix(2)];
}

const rgb = ([r, g, b]) => `rgb(${r},${g},${b})`;
const inkOn = ([r, g, b]) => (0.2126 * r + 0.7152 * g + 0.0722 * b > 120 ? 'black' : 'white');

/** A short value for a cell: as the plots print it. */
function short(x) {
  const a = Math.abs(x);
  if (a >= 1000) return `${(x / 1000).toFixed(1)}k`;
  if (a >= 100) return x.toFixed(0);
  if (a >= 10) return x.toFixed(1);
  return x.toFixed(2);
}

/**
 * A value map: `scenario` (rows, cols), `map` (kinds, symbols, starts), `values` and
 * `policy` per state, `agreement` per state or null, the greedy `path` (cells), and
 * `agent` (a state to mark) or null. `onCell(row, col)` is called on a click.
 */
export function mapSvg({ scenario, map, values, policy, agreement, path, agent, onCell }) {
  const { rows, cols } = scenario;
  const cell = Math.max(12, Math.min(56, Math.floor(560 / cols), Math.floor(360 / rows)));
  const bar = 70;
  const width = cols * cell + bar;
  const height = rows * cell + 4;
  const svg = el('svg', { width, height, viewBox: `0 0 ${width} ${height}`, role: 'img', 'font-family': 'sans-serif' });
  const finite = values.filter((v, s) => v !== null && hasValue(map.kinds[s]));
  const lo = finite.length ? Math.min(...finite) : 0;
  const hi = finite.length ? Math.max(...finite) : 0;
  for (let s = 0; s < rows * cols; s++) {
    const r = Math.floor(s / cols);
    const c = s % cols;
    const kind = map.kinds[s];
    const x = c * cell;
    const y = r * cell + 2;
    const value = values[s];
    let fill = kind === 'wall' ? WALL : ['goal', 'hole', 'cliff'].includes(kind) ? TERMINAL : value === null ? NO_VALUE : null;
    const colour = fill ? null : heat(value, lo, hi);
    fill = fill ?? rgb(colour);
    const ink = colour ? inkOn(colour) : kind === 'wall' ? 'white' : 'black';
    const g = el('g', { class: 'cell', 'data-row': r, 'data-col': c });
    g.append(el('rect', { x, y, width: cell, height: cell, fill, stroke: 'white' }));
    const cx = x + cell / 2;
    const cy = y + cell / 2;
    const inset = Math.max(1, cell / 8);
    if (kind === 'goal') {
      g.append(el('rect', { x: x + inset, y: y + inset, width: cell - 2 * inset, height: cell - 2 * inset, fill: 'none', stroke: GOAL, 'stroke-width': Math.max(2, cell / 16) }));
      g.append(el('text', { x: cx, y: cy, 'text-anchor': 'middle', 'dominant-baseline': 'central', fill: GOAL, 'font-size': cell * 0.42 }, 'G'));
    } else if (kind === 'hole' || kind === 'cliff') {
      const a = x + inset * 2;
      const b = x + cell - inset * 2;
      const t = y + inset * 2;
      const d = y + cell - inset * 2;
      g.append(el('path', { d: `M${a},${t}L${b},${d}M${a},${d}L${b},${t}`, stroke: HOLE, 'stroke-width': Math.max(2, cell / 14) }));
    } else if (kind.startsWith('exit')) {
      g.append(el('rect', { x: x + 2, y: y + 2, width: cell - 4, height: cell - 4, fill: 'none', stroke: kind === 'exit-success' ? GOAL : HOLE, 'stroke-width': 2 }));
      g.append(el('text', { x: cx, y: cy - cell / 10, 'text-anchor': 'middle', 'dominant-baseline': 'central', fill: ink, 'font-size': cell * 0.3 }, map.symbols[s]));
    } else if (kind !== 'wall' && policy[s]) {
      const faint = agreement && agreement[s] !== null && agreement[s] < 1;
      g.append(el('text', { x: cx, y: cy, 'text-anchor': 'middle', 'dominant-baseline': 'central', fill: ink, opacity: faint ? 0.35 : 1, 'font-size': cell * 0.5, class: 'arrow' }, GLYPHS[policy[s]] ?? '?'));
    }
    if (map.starts.includes(s) && cell >= 24) {
      g.append(el('text', { x: x + 3, y: y + cell * 0.22, fill: ink, 'font-size': Math.max(10, cell * 0.22) }, 'S'));
    }
    if (cell >= 48 && hasValue(kind) && value !== null && !kind.startsWith('exit')) {
      g.append(el('text', { x: cx, y: y + cell - 5, 'text-anchor': 'middle', fill: ink, 'font-size': cell * 0.2 }, short(value)));
    }
    if (onCell) g.addEventListener('click', () => onCell(r, c));
    svg.append(g);
  }
  if (path && path.length > 1) {
    const points = path.map((s) => `${(s % cols) * cell + cell / 2},${Math.floor(s / cols) * cell + 2 + cell / 2}`);
    svg.append(el('polyline', { points: points.join(' '), fill: 'none', stroke: 'rgb(213,94,0)', 'stroke-width': Math.max(2, cell / 12), 'stroke-linejoin': 'round', opacity: 0.8, class: 'path' }));
  }
  if (agent !== null && agent !== undefined) {
    svg.append(el('circle', { cx: (agent % cols) * cell + cell / 2, cy: Math.floor(agent / cols) * cell + 2 + cell / 2, r: cell / 4, fill: 'rgb(230,159,0)', stroke: 'black', class: 'agent' }));
  }
  // The colour bar, lowest value at the bottom.
  const bx = cols * cell + 12;
  const steps = 20;
  for (let i = 0; i < steps; i++) {
    const t = lo + ((hi - lo) * (steps - 1 - i)) / (steps - 1);
    svg.append(el('rect', { x: bx, y: 2 + (i * rows * cell) / steps, width: 14, height: (rows * cell) / steps + 0.5, fill: rgb(heat(t, lo, hi)) }));
  }
  svg.append(el('text', { x: bx + 18, y: 12, 'font-size': 12 }, short(hi)));
  svg.append(el('text', { x: bx + 18, y: rows * cell, 'font-size': 12 }, short(lo)));
  return svg;
}

/** A centred moving average of `xs`, `half` episodes either side (none when 0). */
function smooth(xs, half) {
  if (half === 0) return xs;
  return xs.map((_, i) => {
    const part = xs.slice(Math.max(0, i - half), i + half + 1);
    return part.reduce((a, b) => a + b, 0) / part.length;
  });
}

/** The learning curves of `report` (the run JSON): mean return per episode with a band
 * of one standard deviation, and the optimum's return when the task is undiscounted. */
export function curvesSvg(report) {
  const W = 900;
  const H = 420;
  const left = 80;
  const right = 24;
  const top = 40;
  const bottom = 50;
  const learners = report.learners.filter((l) => l.curve.return_mean.length > 0);
  const episodes = Math.max(2, ...learners.map((l) => l.curve.return_mean.length));
  const half = episodes >= 100 ? Math.floor(episodes / 100) * 2 + 1 : 0;
  const curves = learners.map((l) => ({
    mean: smooth(l.curve.return_mean.map((x) => x ?? 0), half),
    sd: smooth(l.curve.return_sd.map((x) => x ?? 0), half),
  }));
  const optimum = report.scenario.discount >= 1 ? report.optimal.evaluation.expected_return : null;
  const all = curves.flatMap((c) => c.mean).sort((a, b) => a - b);
  let lo = all.length ? all[Math.floor(all.length * 0.05)] : 0;
  let hi = all.length ? all[all.length - 1] : 1;
  if (optimum !== null) {
    lo = Math.min(lo, optimum);
    hi = Math.max(hi, optimum);
  }
  if (hi - lo < 1e-9) {
    lo -= 1;
    hi += 1;
  }
  const pad = (hi - lo) * 0.05;
  lo -= pad;
  hi += pad;
  const X = (e) => left + ((e - 1) / (episodes - 1)) * (W - left - right);
  const Y = (v) => top + ((hi - Math.min(Math.max(v, lo), hi)) / (hi - lo)) * (H - top - bottom);
  const svg = el('svg', { width: W, height: H, viewBox: `0 0 ${W} ${H}`, role: 'img', 'font-family': 'sans-serif', class: 'curves' });
  svg.append(el('text', { x: W / 2, y: 18, 'text-anchor': 'middle', 'font-size': 15 },
    half ? `mean over runs, moving average of ${half * 2 + 1} episodes` : 'mean over runs'));
  for (let i = 0; i <= 5; i++) {
    const v = lo + ((hi - lo) * i) / 5;
    svg.append(el('line', { x1: left, x2: W - right, y1: Y(v), y2: Y(v), stroke: 'rgb(215,215,215)' }));
    svg.append(el('text', { x: left - 6, y: Y(v), 'text-anchor': 'end', 'dominant-baseline': 'central', 'font-size': 12 }, v.toFixed(Math.abs(hi - lo) < 10 ? 2 : 0)));
  }
  for (let i = 0; i <= 5; i++) {
    const e = 1 + Math.round(((episodes - 1) * i) / 5);
    svg.append(el('text', { x: X(e), y: H - bottom + 18, 'text-anchor': 'middle', 'font-size': 12 }, String(e)));
  }
  svg.append(el('text', { x: (left + W - right) / 2, y: H - 8, 'text-anchor': 'middle', 'font-size': 14 }, 'Episodes'));
  svg.append(el('text', { x: 14, y: (top + H - bottom) / 2, 'text-anchor': 'middle', 'font-size': 14, transform: `rotate(-90 14 ${(top + H - bottom) / 2})` }, 'Sum of rewards during episode'));
  const stride = Math.max(1, Math.ceil(episodes / 1000));
  curves.forEach(({ mean, sd }, i) => {
    const colour = PALETTE[i % 8];
    const idx = mean.map((_, e) => e).filter((e) => e % stride === 0);
    const upper = idx.map((e) => `${X(e + 1)},${Y(mean[e] + sd[e])}`);
    const lower = idx.reverse().map((e) => `${X(e + 1)},${Y(mean[e] - sd[e])}`);
    svg.append(el('polygon', { points: [...upper, ...lower].join(' '), fill: colour, 'fill-opacity': 0.15 }));
  });
  curves.forEach(({ mean }, i) => {
    const colour = PALETTE[i % 8];
    const points = mean.map((m, e) => [e, m]).filter(([e]) => e % stride === 0).map(([e, m]) => `${X(e + 1)},${Y(m)}`);
    svg.append(el('polyline', { points: points.join(' '), fill: 'none', stroke: colour, 'stroke-width': 2, class: 'curve' }));
  });
  const legend = learners.map((l, i) => [l.name, PALETTE[i % 8], '']);
  if (optimum !== null) {
    svg.append(el('line', { x1: left, x2: W - right, y1: Y(optimum), y2: Y(optimum), stroke: 'rgb(90,90,90)', 'stroke-dasharray': '8 6', class: 'optimum' }));
    legend.push([`optimal policy (${optimum.toFixed(2)})`, 'rgb(90,90,90)', '8 6']);
  }
  legend.forEach(([name, colour, dash], i) => {
    const y = H - bottom - 16 - (legend.length - 1 - i) * 20;
    svg.append(el('line', { x1: W - 260, x2: W - 236, y1: y, y2: y, stroke: colour, 'stroke-width': 2, 'stroke-dasharray': dash }));
    svg.append(el('text', { x: W - 230, y, 'dominant-baseline': 'central', 'font-size': 13 }, name));
  });
  return svg;
}
