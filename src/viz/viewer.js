// symdyn's scene viewer: a small WebGL renderer for the shapes a symdyn scene holds (boxes, spheres,
// ellipsoids, cylinders, capsules, meshes, links, lines, trails, axes, a grid), posed per sample
// from the data written beside it, with play/pause, a time slider, speed, orbit/pan/zoom and the
// time plots linked to the playhead. Nothing is fetched: the page carries everything.
(function () {
  "use strict";
  const S = JSON.parse(document.getElementById("symdyn-scene").textContent);
  const bin = atob(document.getElementById("symdyn-data").textContent.trim());
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  const D = new Float32Array(bytes.buffer);
  const W = S.width; // outputs per sample
  const T = S.times;
  const n = T.length;

  // ---- small linear algebra (column-major 4x4, as WebGL takes them) -------------------------------
  const mat = {
    mul(a, b) {
      const o = new Float32Array(16);
      for (let c = 0; c < 4; c++)
        for (let r = 0; r < 4; r++) {
          let s = 0;
          for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
          o[c * 4 + r] = s;
        }
      return o;
    },
    // A pose: rotation R (rows first, 3x3) and position p.
    pose(R, p) {
      return new Float32Array([R[0], R[3], R[6], 0, R[1], R[4], R[7], 0, R[2], R[5], R[8], 0, p[0], p[1], p[2], 1]);
    },
    scale(s) {
      return new Float32Array([s[0], 0, 0, 0, 0, s[1], 0, 0, 0, 0, s[2], 0, 0, 0, 0, 1]);
    },
  };
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const mulv = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };
  // The rotation (rows first) taking z to the unit vector d.
  function alongZ(d) {
    const z = norm(d);
    const h = Math.abs(z[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    const x = norm(sub(h, mulv(z, dot(h, z))));
    const y = cross(z, x);
    return [x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]];
  }

  // ---- the camera, the same as the writer's (symdyn::viz projects with it) -------------------------
  const cam = { target: S.camera.target.slice(), up: S.camera.up, fov: S.camera.fov_deg * Math.PI / 180 };
  {
    const e = sub(S.camera.eye, S.camera.target);
    cam.dist = Math.hypot(e[0], e[1], e[2]);
    // Yaw and pitch of the eye about the target in an up-aligned basis.
    const up = cam.up, f = norm(S.camera.forward_hint);
    const right = norm(cross(f, up));
    const fwd = cross(up, right);
    cam.basis = [right, fwd, up];
    const ed = norm(e);
    cam.pitch = Math.asin(Math.max(-1, Math.min(1, dot(ed, up))));
    cam.yaw = Math.atan2(dot(ed, right), -dot(ed, fwd));
  }
  // A following camera's target moves with the followed point (S.follow, its slot), from where it
  // was at the first sample; the user's pan moves cam.target itself.
  cam.shift = [0, 0, 0];
  function target() { return add(cam.target, cam.shift); }
  function eye() {
    const [right, fwd, up] = cam.basis;
    const cp = Math.cos(cam.pitch), sp = Math.sin(cam.pitch);
    const d = add(add(mulv(right, cp * Math.sin(cam.yaw)), mulv(fwd, -cp * Math.cos(cam.yaw))), mulv(up, sp));
    return add(target(), mulv(d, cam.dist));
  }
  function viewProj(aspect) {
    const e = eye();
    const f = norm(sub(target(), e));
    const s = norm(cross(f, cam.up));
    const u = cross(s, f);
    const view = new Float32Array([s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0,
      -dot(s, e), -dot(u, e), dot(f, e), 1]);
    const near = cam.dist / 100, far = cam.dist * 100;
    const t = 1 / Math.tan(cam.fov / 2);
    const proj = new Float32Array([t / aspect, 0, 0, 0, 0, t, 0, 0, 0, 0, (far + near) / (near - far), -1,
      0, 0, 2 * far * near / (near - far), 0]);
    return mat.mul(proj, view);
  }

  // ---- WebGL --------------------------------------------------------------------------------------
  const canvas = document.getElementById("symdyn-view");
  const gl = canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) { document.getElementById("symdyn-status").textContent = "WebGL is not available in this browser."; return; }
  function shader(type, src) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  const prog = gl.createProgram();
  gl.attachShader(prog, shader(gl.VERTEX_SHADER,
    "attribute vec3 p; attribute vec3 nrm; uniform mat4 vp, m; uniform mat3 nm; varying vec3 vn;" +
    "void main(){ vn = nm * nrm; gl_Position = vp * m * vec4(p, 1.0); }"));
  gl.attachShader(prog, shader(gl.FRAGMENT_SHADER,
    "precision mediump float; uniform vec4 col; uniform vec3 light; uniform float lit; varying vec3 vn;" +
    "void main(){ float d = lit > 0.5 ? 0.35 + 0.65 * abs(dot(normalize(vn), light)) : 1.0;" +
    " gl_FragColor = vec4(col.rgb * d, col.a); }"));
  gl.linkProgram(prog);
  gl.useProgram(prog);
  const loc = {
    p: gl.getAttribLocation(prog, "p"), n: gl.getAttribLocation(prog, "nrm"),
    vp: gl.getUniformLocation(prog, "vp"), m: gl.getUniformLocation(prog, "m"), nm: gl.getUniformLocation(prog, "nm"),
    col: gl.getUniformLocation(prog, "col"), light: gl.getUniformLocation(prog, "light"), lit: gl.getUniformLocation(prog, "lit"),
  };
  function buffer(arr) {
    const b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(arr), gl.STATIC_DRAW);
    return b;
  }
  function geometry(pos, nrm) { return { pos: buffer(pos), nrm: buffer(nrm), count: pos.length / 3 }; }
  // Unit solids.
  function sphereGeo(lat, lon) {
    const p = [], q = [];
    const v = (a, b) => [Math.sin(a) * Math.cos(b), Math.sin(a) * Math.sin(b), Math.cos(a)];
    for (let i = 0; i < lat; i++)
      for (let j = 0; j < lon; j++) {
        const a0 = Math.PI * i / lat, a1 = Math.PI * (i + 1) / lat, b0 = 2 * Math.PI * j / lon, b1 = 2 * Math.PI * (j + 1) / lon;
        for (const t of [[a0, b0], [a1, b0], [a1, b1], [a0, b0], [a1, b1], [a0, b1]]) { const w = v(t[0], t[1]); p.push(...w); q.push(...w); }
      }
    return geometry(p, q);
  }
  function cylinderGeo(seg) { // radius 1, z from -0.5 to 0.5, with caps
    const p = [], q = [];
    for (let j = 0; j < seg; j++) {
      const b0 = 2 * Math.PI * j / seg, b1 = 2 * Math.PI * (j + 1) / seg;
      const c0 = [Math.cos(b0), Math.sin(b0)], c1 = [Math.cos(b1), Math.sin(b1)];
      for (const [c, z] of [[c0, -0.5], [c1, -0.5], [c1, 0.5], [c0, -0.5], [c1, 0.5], [c0, 0.5]]) { p.push(c[0], c[1], z); q.push(c[0], c[1], 0); }
      for (const z of [-0.5, 0.5]) { p.push(0, 0, z, c0[0], c0[1], z, c1[0], c1[1], z); q.push(0, 0, z * 2, 0, 0, z * 2, 0, 0, z * 2); }
    }
    return geometry(p, q);
  }
  function boxGeo() {
    const p = [], q = [];
    for (let ax = 0; ax < 3; ax++)
      for (const s of [-1, 1]) {
        const u = (ax + 1) % 3, w = (ax + 2) % 3;
        const corner = (a, b) => { const c = [0, 0, 0]; c[ax] = s * 0.5; c[u] = a * 0.5; c[w] = b * 0.5; return c; };
        const nn = [0, 0, 0]; nn[ax] = s;
        for (const [a, b] of [[-1, -1], [1, -1], [1, 1], [-1, -1], [1, 1], [-1, 1]]) { p.push(...corner(a, b)); q.push(...nn); }
      }
    return geometry(p, q);
  }
  function capsuleGeo(r, len) { // along z, total length len + 2r, built once per capsule
    const p = [], q = [], lat = 12, lon = 20;
    for (let i = 0; i < lat; i++)
      for (let j = 0; j < lon; j++) {
        const a0 = Math.PI * i / lat, a1 = Math.PI * (i + 1) / lat, b0 = 2 * Math.PI * j / lon, b1 = 2 * Math.PI * (j + 1) / lon;
        for (const [a, b] of [[a0, b0], [a1, b0], [a1, b1], [a0, b0], [a1, b1], [a0, b1]]) {
          const w = [Math.sin(a) * Math.cos(b), Math.sin(a) * Math.sin(b), Math.cos(a)];
          const off = a < Math.PI / 2 - 1e-9 ? len / 2 : (a > Math.PI / 2 + 1e-9 ? -len / 2 : 0);
          p.push(w[0] * r, w[1] * r, w[2] * r + off); q.push(...w);
        }
      }
    for (let j = 0; j < lon; j++) {
      const b0 = 2 * Math.PI * j / lon, b1 = 2 * Math.PI * (j + 1) / lon;
      const c0 = [Math.cos(b0), Math.sin(b0)], c1 = [Math.cos(b1), Math.sin(b1)];
      for (const [c, z] of [[c0, -1], [c1, -1], [c1, 1], [c0, -1], [c1, 1], [c0, 1]]) { p.push(c[0] * r, c[1] * r, z * len / 2); q.push(c[0], c[1], 0); }
    }
    return geometry(p, q);
  }
  const G = { sphere: sphereGeo(16, 24), cylinder: cylinderGeo(24), box: boxGeo() };
  const lineBuf = gl.createBuffer();

  function draw(geo, model, color, lit) {
    gl.bindBuffer(gl.ARRAY_BUFFER, geo.pos);
    gl.enableVertexAttribArray(loc.p);
    gl.vertexAttribPointer(loc.p, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, geo.nrm);
    gl.enableVertexAttribArray(loc.n);
    gl.vertexAttribPointer(loc.n, 3, gl.FLOAT, false, 0, 0);
    gl.uniformMatrix4fv(loc.m, false, model);
    // Normals: the model's rotation and inverse scale (the model is a rotation times a diagonal scale).
    const nm = new Float32Array(9);
    for (let c = 0; c < 3; c++) {
      const l2 = model[c * 4] ** 2 + model[c * 4 + 1] ** 2 + model[c * 4 + 2] ** 2 || 1;
      for (let r = 0; r < 3; r++) nm[c * 3 + r] = model[c * 4 + r] / l2;
    }
    gl.uniformMatrix3fv(loc.nm, false, nm);
    gl.uniform4f(loc.col, color[0], color[1], color[2], color.length > 3 ? color[3] : 1);
    gl.uniform1f(loc.lit, lit ? 1 : 0);
    gl.drawArrays(gl.TRIANGLES, 0, geo.count);
  }
  function drawLines(points, color) { // points: flat xyz pairs
    if (!points.length) return;
    gl.bindBuffer(gl.ARRAY_BUFFER, lineBuf);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(points), gl.DYNAMIC_DRAW);
    gl.enableVertexAttribArray(loc.p);
    gl.vertexAttribPointer(loc.p, 3, gl.FLOAT, false, 0, 0);
    gl.disableVertexAttribArray(loc.n);
    gl.vertexAttrib3f(loc.n, 0, 0, 1);
    gl.uniformMatrix4fv(loc.m, false, mat.scale([1, 1, 1]));
    gl.uniform4f(loc.col, color[0], color[1], color[2], 1);
    gl.uniform1f(loc.lit, 0);
    gl.drawArrays(gl.LINES, 0, points.length / 3);
  }

  const meshGeo = (S.meshes || []).map((m) => geometry(m.positions, m.normals));
  const capsGeo = {};
  for (const s of S.shapes) if (s.kind === "capsule") capsGeo[s.name] = capsuleGeo(s.radius, s.length);

  // Reading the samples.
  const row = (i) => D.subarray(i * W, (i + 1) * W);
  const vec3 = (r, at) => [r[at], r[at + 1], r[at + 2]];
  const rot = (r, at) => Array.from(r.subarray(at, at + 9));
  function localModel(s) { // the shape's own offset, rotation and scale
    const R = s.rotation, o = s.offset;
    let sc = [1, 1, 1];
    if (s.kind === "box") sc = s.size;
    else if (s.kind === "sphere") sc = [s.radius, s.radius, s.radius];
    else if (s.kind === "ellipsoid") sc = s.semi_axes;
    else if (s.kind === "cylinder") sc = [s.radius, s.radius, s.length];
    else if (s.kind === "mesh") sc = s.scale;
    return mat.mul(mat.pose(R, o), mat.scale(sc));
  }
  const locals = S.shapes.map(localModel);
  const ellLocal = S.ellipsoids.map((e) => mat.mul(mat.pose(e.rotation, [0, 0, 0]), mat.scale(e.semi_axes)));
  function tensionColor(t) { // blue slack, to red pulling or green pushing at the run's largest tension
    const k = Math.max(-1, Math.min(1, t / (S.tension_scale || 1))), slack = [0.3, 0.45, 0.85];
    const to = k >= 0 ? [0.9, 0.12, 0.12] : [0.1, 0.7, 0.2], a = Math.abs(k);
    return slack.map((c, i) => c + (to[i] - c) * a);
  }
  function linkModel(a, b, radius) {
    const d = sub(b, a);
    const len = Math.hypot(d[0], d[1], d[2]);
    if (len < 1e-12) return null;
    return mat.mul(mat.pose(alongZ(d), mulv(add(a, b), 0.5)), mat.scale([radius, radius, len]));
  }

  // ---- drawing one instant -----------------------------------------------------------------------
  let index = 0;
  function frameAt(t) { // the last sample at or before t
    let lo = 0, hi = n - 1;
    if (t >= T[hi]) return hi;
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (T[mid] <= t) lo = mid; else hi = mid; }
    return lo;
  }
  function render() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(0.97, 0.97, 0.98, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    if (S.follow !== null) cam.shift = sub(vec3(row(index), S.follow), vec3(row(0), S.follow));
    gl.uniformMatrix4fv(loc.vp, false, viewProj(canvas.width / canvas.height));
    const f = norm(sub(target(), eye()));
    gl.uniform3f(loc.light, -f[0], -f[1], -f[2]);
    const r = row(index);
    if (S.grid) drawLines(S.grid, [0.78, 0.78, 0.8]);
    // Axes of frames.
    const axes = [];
    const axisColors = [[0.85, 0.2, 0.2], [0.2, 0.7, 0.2], [0.2, 0.3, 0.9]];
    for (let k = 0; k < 3; k++) {
      const pts = [];
      for (const fr of S.frames) {
        const p = vec3(r, fr.slot), R = rot(r, fr.slot + 3);
        pts.push(...p, ...add(p, mulv([R[k], R[3 + k], R[6 + k]], S.axis_length)));
      }
      axes.push(pts);
    }
    axes.forEach((pts, k) => drawLines(pts, axisColors[k]));
    // Opaque shapes first; translucent ones (and the ellipsoids of inertia) last, without writing
    // depth, so that what is inside them still shows.
    const shapeDraw = (i, s) => {
      const m = mat.mul(mat.pose(rot(r, s.slot + 3), vec3(r, s.slot)), locals[i]);
      const geo = s.kind === "capsule" ? capsGeo[s.name] : s.kind === "mesh" ? meshGeo[s.mesh] :
        s.kind === "box" ? G.box : s.kind === "cylinder" ? G.cylinder : G.sphere;
      draw(geo, m, [...s.color, s.opacity], true);
    };
    for (const [i, s] of S.shapes.entries()) if (s.opacity >= 1) shapeDraw(i, s);
    for (const l of S.lines) {
      const a = vec3(r, l.from), b = vec3(r, l.to);
      const color = l.tension !== null ? tensionColor(r[l.tension]) : l.color;
      // Links and pathways with a tension are drawn solid (a muscle's colour must be seen); other
      // lines as lines.
      if (l.link || l.tension !== null) {
        const m = linkModel(a, b, l.link ? S.link_radius : 0.6 * S.link_radius);
        if (m) draw(G.cylinder, m, color, true);
      } else drawLines([...a, ...b], color);
    }
    for (const mk of S.markers) {
      const p = vec3(r, mk.slot);
      draw(G.sphere, mat.mul(mat.pose([1, 0, 0, 0, 1, 0, 0, 0, 1], p), mat.scale([S.marker_radius, S.marker_radius, S.marker_radius])), mk.color, true);
    }
    for (const tr of S.trails) {
      const pts = [];
      for (let i = 1; i <= index; i++) pts.push(...vec3(row(i - 1), tr.slot), ...vec3(row(i), tr.slot));
      drawLines(pts, tr.color);
    }
    // Translucent things: one face each (seen through, the front and back halves look alike, and
    // a software renderer pays for every layer: the bicycle seen close went from 11 to ... ms).
    gl.depthMask(false);
    gl.enable(gl.CULL_FACE);
    for (const [i, s] of S.shapes.entries()) if (s.opacity < 1) shapeDraw(i, s);
    for (const [i, e] of S.ellipsoids.entries()) {
      const m = mat.mul(mat.pose(rot(r, e.slot + 3), vec3(r, e.slot)), ellLocal[i]);
      draw(G.sphere, m, [...e.color, 0.22], true);
    }
    gl.disable(gl.CULL_FACE);
    gl.depthMask(true);
    plots();
    xyPlots();
    label.textContent = `t = ${T[index].toFixed(3)} s`;
    slider.value = String(T[index]);
  }

  // ---- time plots linked to the playhead ----------------------------------------------------------
  const plotCanvas = document.getElementById("symdyn-plots");
  const pctx = plotCanvas.getContext("2d");
  function ticks(lo, hi, count) { // round steps (at least two ticks), as many digits as the step needs
    const span = hi - lo || Math.abs(hi) || 1;
    const raw = span / count, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    let step = [1, 2, 5, 10].map((k) => k * mag).find((s) => s >= raw);
    while (Math.floor(hi / step) - Math.ceil(lo / step) < 1) step /= 2;
    const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push([v, (Math.abs(v) < step * 1e-6 ? 0 : v).toFixed(digits)]);
    return out;
  }
  function plots() {
    const cols = S.plots;
    if (!cols.length) return;
    const w = plotCanvas.clientWidth, h = plotCanvas.clientHeight;
    if (plotCanvas.width !== w || plotCanvas.height !== h) { plotCanvas.width = w; plotCanvas.height = h; }
    pctx.clearRect(0, 0, w, h);
    const left = 70, right = 10, strip = h / cols.length;
    pctx.font = "11px sans-serif";
    const t0 = T[0], t1 = T[n - 1] > t0 ? T[n - 1] : t0 + 1;
    const X = (t) => left + (w - left - right) * (t - t0) / (t1 - t0);
    cols.forEach((c, k) => {
      const top = k * strip + 6, bottom = (k + 1) * strip - 14;
      let lo = Math.min(...c.values), hi = Math.max(...c.values);
      if (!(hi > lo)) { const m = Math.abs(lo) || 1; lo -= m * 0.5; hi += m * 0.5; }
      const Y = (v) => bottom - (bottom - top) * (v - lo) / (hi - lo);
      pctx.strokeStyle = "#ccc"; pctx.fillStyle = "#555";
      for (const [v, s] of ticks(lo, hi, strip < 90 ? 2 : 4)) { pctx.beginPath(); pctx.moveTo(left, Y(v)); pctx.lineTo(w - right, Y(v)); pctx.stroke(); pctx.fillText(s, 4, Y(v) + 4); }
      pctx.fillStyle = "#222"; pctx.fillText(c.label, left + 4, top + 10);
      pctx.strokeStyle = "#2a62d8"; pctx.beginPath();
      c.values.forEach((v, i) => { const x = X(T[i]), y = Y(v); if (i) pctx.lineTo(x, y); else pctx.moveTo(x, y); });
      pctx.stroke();
    });
    pctx.fillStyle = "#555";
    for (const [v, s] of ticks(t0, t1, 8)) pctx.fillText(s, X(v) - 8, h - 2);
    pctx.strokeStyle = "#d33"; pctx.beginPath(); pctx.moveTo(X(T[index]), 0); pctx.lineTo(X(T[index]), h - 12); pctx.stroke();
    plotCanvas.onclick = (ev) => { const b = plotCanvas.getBoundingClientRect(); seek(t0 + (ev.clientX - b.left - left) / (w - left - right) * (t1 - t0)); };
  }

  // ---- x-y plots (paths, phase portraits), a dot at the playhead ----------------------------------
  const xyCanvas = document.getElementById("symdyn-xy");
  const xctx = xyCanvas.getContext("2d");
  function range(v) { let lo = Math.min(...v), hi = Math.max(...v); if (!(hi > lo)) { const m = Math.abs(lo) || 1; lo -= m * 0.5; hi += m * 0.5; } const pad = 0.05 * (hi - lo); return [lo - pad, hi + pad]; }
  function xyPlots() {
    const ps = S.xy;
    if (!ps.length) return;
    const w = xyCanvas.clientWidth, h = xyCanvas.clientHeight;
    if (xyCanvas.width !== w || xyCanvas.height !== h) { xyCanvas.width = w; xyCanvas.height = h; }
    xctx.clearRect(0, 0, w, h);
    xctx.font = "11px sans-serif";
    const cell = Math.min(w / ps.length, 1.4 * h), left = 60, bottom = 30, top = 8, right = 12;
    ps.forEach((p, k) => {
      const x0 = k * cell + left, x1 = (k + 1) * cell - right, y0 = h - bottom, y1 = top;
      let [ax, bx] = range(p.x), [ay, by] = range(p.y);
      if (p.equal) { // one unit as long on both axes: the shorter range widened about its centre
        const sx = (bx - ax) / (x1 - x0), sy = (by - ay) / (y0 - y1);
        if (sx < sy) { const c = 0.5 * (ax + bx), r = 0.5 * sy * (x1 - x0); ax = c - r; bx = c + r; }
        else { const c = 0.5 * (ay + by), r = 0.5 * sx * (y0 - y1); ay = c - r; by = c + r; }
      }
      const X = (v) => x0 + (x1 - x0) * (v - ax) / (bx - ax), Y = (v) => y0 - (y0 - y1) * (v - ay) / (by - ay);
      xctx.strokeStyle = "#ccc"; xctx.fillStyle = "#555";
      for (const [v, s] of ticks(ax, bx, 4)) { xctx.beginPath(); xctx.moveTo(X(v), y0); xctx.lineTo(X(v), y1); xctx.stroke(); xctx.fillText(s, X(v) - 8, y0 + 12); }
      for (const [v, s] of ticks(ay, by, 4)) { xctx.beginPath(); xctx.moveTo(x0, Y(v)); xctx.lineTo(x1, Y(v)); xctx.stroke(); xctx.fillText(s, x0 - 44, Y(v) + 4); }
      xctx.fillStyle = "#222"; xctx.fillText(p.x_label, 0.5 * (x0 + x1) - 20, h - 4);
      xctx.save(); xctx.translate(k * cell + 10, 0.5 * (y0 + y1) + 20); xctx.rotate(-Math.PI / 2); xctx.fillText(p.y_label, 0, 0); xctx.restore();
      xctx.strokeStyle = "#2a62d8"; xctx.beginPath();
      p.x.forEach((v, i) => { const px = X(v), py = Y(p.y[i]); if (i) xctx.lineTo(px, py); else xctx.moveTo(px, py); });
      xctx.stroke();
      xctx.fillStyle = "#d33"; xctx.beginPath(); xctx.arc(X(p.x[index]), Y(p.y[index]), 4, 0, 2 * Math.PI); xctx.fill();
    });
  }

  // ---- playing, seeking, the camera's mouse -------------------------------------------------------
  const slider = document.getElementById("symdyn-slider");
  const label = document.getElementById("symdyn-time");
  const button = document.getElementById("symdyn-play");
  const speed = document.getElementById("symdyn-speed");
  slider.min = String(T[0]); slider.max = String(T[n - 1]); slider.step = "any";
  let playing = false, clock = 0, last = 0;
  function seek(t) { index = frameAt(Math.max(T[0], Math.min(T[n - 1], t))); clock = T[index]; render(); }
  function setPlaying(on) { playing = on; button.textContent = on ? "pause" : "play"; if (on) { last = performance.now(); requestAnimationFrame(tick); } }
  function tick(now) {
    if (!playing) return;
    clock += (now - last) / 1000 * Number(speed.value);
    last = now;
    if (clock > T[n - 1]) clock = T[0];
    index = frameAt(clock);
    render();
    requestAnimationFrame(tick);
  }
  button.onclick = () => setPlaying(!playing);
  slider.oninput = () => { setPlaying(false); seek(Number(slider.value)); };
  let drag = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("mousedown", (e) => { drag = { x: e.clientX, y: e.clientY, pan: e.button !== 0 || e.shiftKey }; });
  window.addEventListener("mouseup", () => { drag = null; });
  window.addEventListener("mousemove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      const f = norm(sub(target(), eye())), s = norm(cross(f, cam.up)), u = cross(s, f);
      const k = cam.dist * Math.tan(cam.fov / 2) * 2 / canvas.clientHeight;
      cam.target = add(cam.target, add(mulv(s, -dx * k), mulv(u, dy * k)));
    } else {
      cam.yaw += dx * 0.01;
      cam.pitch = Math.max(-1.5, Math.min(1.5, cam.pitch + dy * 0.01));
    }
    render();
  });
  canvas.addEventListener("wheel", (e) => { e.preventDefault(); cam.dist *= Math.exp(e.deltaY * 0.001); render(); }, { passive: false });
  window.addEventListener("resize", render);

  // For tests and reports: the instant shown, seeking, and the frame time of a run of draws.
  window.symdyn = {
    seek, time: () => T[index], playing: () => playing, play: () => setPlaying(true), pause: () => setPlaying(false),
    // Each frame drawn to completion (gl.finish) and timed alone: the median and the slowest tenth
    // (a mean over queued frames hid stalls in some frames and counted others' work twice).
    frameTime(frames) {
      const dt = [];
      for (let i = 0; i < frames; i++) { const t0 = performance.now(); index = i % n; render(); gl.finish(); dt.push(performance.now() - t0); }
      dt.sort((a, b) => a - b);
      return { median: dt[Math.floor(dt.length / 2)], p90: dt[Math.floor(dt.length * 0.9)] };
    },
  };
  // `page.html#t=<seconds>` shows that instant, paused; `#slide=<seconds>` moves the slider there as a
  // hand would (its input event); `&view` shows the scene alone, filling the window (for screenshots
  // that the writer's camera can be checked against). Otherwise the run plays from the start.
  const hash = window.location.hash;
  if (/[#&]view\b/.test(hash)) {
    document.body.classList.add("symdyn-view-only");
  }
  const m = /[#&]t=([-+0-9.eE]+)/.exec(hash);
  const sl = /[#&]slide=([-+0-9.eE]+)/.exec(hash);
  if (m) { seek(Number(m[1])); }
  else if (sl) { seek(T[0]); slider.value = sl[1]; slider.dispatchEvent(new Event("input")); }
  else { seek(T[0]); setPlaying(true); }
  render();
  // `&frames=<n>`: draws n successive samples and records the median time per frame and the 90th
  // percentile (ms), for a report of what the page costs in a given browser.
  const fb = /[#&]frames=([0-9]+)/.exec(hash);
  if (fb) { const ft = window.symdyn.frameTime(Number(fb[1])); document.body.dataset.frameMs = ft.median.toFixed(3); document.body.dataset.frameMsP90 = ft.p90.toFixed(3); }
  document.body.dataset.ready = "1";
  window.addEventListener("hashchange", () => { const h = /[#&]t=([-+0-9.eE]+)/.exec(window.location.hash); if (h) { setPlaying(false); seek(Number(h[1])); } });
})();
