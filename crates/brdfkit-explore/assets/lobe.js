// The 3D lobe in WebGL2. The radii are the server's values of f(wo, wi) cos(theta_i) on a
// (theta, phi) grid of wo; this file only turns them into a mesh and draws it (no BRDF code).
// Local frame: z = normal, x = tangent; on screen the normal points up.
'use strict';

const Lobe = (() => {
  let gl = null, canvas = null, meshProg = null, lineProg = null;
  let meshes = []; // {vao, count, color, buffers}
  let lines = null; // {vao, count, buffers}
  let yaw = -0.6, pitch = 0.45, dist = 3.2;
  let error = '';

  const VS = `#version 300 es
  uniform mat4 u_mvp;
  in vec3 a_pos; in vec3 a_nrm;
  out vec3 v_nrm; out vec3 v_pos;
  void main() { v_nrm = a_nrm; v_pos = a_pos; gl_Position = u_mvp * vec4(a_pos, 1.0); }`;
  const FS = `#version 300 es
  precision highp float;
  uniform vec3 u_color; uniform vec3 u_eye;
  in vec3 v_nrm; in vec3 v_pos;
  out vec4 o;
  void main() {
    vec3 n = normalize(v_nrm);
    vec3 v = normalize(u_eye - v_pos);
    if (dot(n, v) < 0.0) n = -n;
    vec3 l = normalize(vec3(0.4, 1.0, 0.6));
    float d = max(dot(n, l), 0.0);
    float s = pow(max(dot(reflect(-l, n), v), 0.0), 24.0);
    vec3 c = u_color * (0.28 + 0.72 * d) + vec3(0.18) * s;
    o = vec4(pow(c, vec3(1.0 / 1.6)), 1.0);
  }`;
  const LVS = `#version 300 es
  uniform mat4 u_mvp;
  in vec3 a_pos; in vec3 a_col;
  out vec3 v_col;
  void main() { v_col = a_col; gl_Position = u_mvp * vec4(a_pos, 1.0); }`;
  const LFS = `#version 300 es
  precision highp float;
  in vec3 v_col; out vec4 o;
  void main() { o = vec4(v_col, 1.0); }`;

  function compile(vs, fs) {
    const p = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      gl.attachShader(p, s);
    }
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    return p;
  }

  function init(c) {
    canvas = c;
    gl = canvas.getContext('webgl2', { antialias: true, preserveDrawingBuffer: true });
    if (!gl) { error = 'WebGL2 is not available in this browser'; return false; }
    meshProg = compile(VS, FS);
    lineProg = compile(LVS, LFS);
    let drag = null;
    canvas.addEventListener('pointerdown', (e) => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
    canvas.addEventListener('pointerup', () => { drag = null; });
    canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      yaw += (e.clientX - drag[0]) * 0.01;
      pitch = Math.max(-1.5, Math.min(1.5, pitch + (e.clientY - drag[1]) * 0.01));
      drag = [e.clientX, e.clientY];
      draw();
    });
    canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      dist = Math.max(1.2, Math.min(12, dist * Math.exp(e.deltaY * 0.001)));
      draw();
    }, { passive: false });
    return true;
  }

  // Local (x, y, z) -> GL (x, z, -y): the normal up, the tangent to the right.
  const toGl = (x, y, z) => [x, z, -y];

  function buffer(vao, prog, name, data, size) {
    const b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    const loc = gl.getAttribLocation(prog, name);
    gl.enableVertexAttribArray(loc);
    gl.vertexAttribPointer(loc, size, gl.FLOAT, false, 0, 0);
    return b;
  }

  function free(m) {
    if (!m) return;
    for (const b of m.buffers) gl.deleteBuffer(b);
    gl.deleteVertexArray(m.vao);
  }

  // lobes: [{color: [r,g,b] in 0..1, n_theta, n_phi, theta_max_deg, values}];
  // scale(v) maps a value to a radius; wi: the incident direction (local).
  function setData(lobes, scale, wi) {
    if (!gl) return;
    for (const m of meshes) free(m);
    meshes = [];
    for (const L of lobes) {
      const nt = L.n_theta, np = L.n_phi, tmax = L.theta_max_deg * Math.PI / 180;
      const pos = new Float32Array((nt + 1) * np * 3);
      for (let t = 0; t <= nt; t++) {
        const th = tmax * t / nt;
        for (let p = 0; p < np; p++) {
          const ph = 2 * Math.PI * p / np;
          const r = scale(L.values[t * np + p]);
          const g = toGl(r * Math.sin(th) * Math.cos(ph), r * Math.sin(th) * Math.sin(ph), r * Math.cos(th));
          pos.set(g, 3 * (t * np + p));
        }
      }
      // Normals from the grid's neighbours (central differences along theta and phi).
      const nrm = new Float32Array(pos.length);
      const at = (t, p) => 3 * (Math.max(0, Math.min(nt, t)) * np + ((p + np) % np));
      for (let t = 0; t <= nt; t++) {
        for (let p = 0; p < np; p++) {
          const a = at(t + 1, p), b = at(t - 1, p), c = at(t, p + 1), d = at(t, p - 1);
          const u = [pos[a] - pos[b], pos[a + 1] - pos[b + 1], pos[a + 2] - pos[b + 2]];
          const v = [pos[c] - pos[d], pos[c + 1] - pos[d + 1], pos[c + 2] - pos[d + 2]];
          let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
          let len = Math.hypot(n[0], n[1], n[2]);
          if (!(len > 1e-12)) { const k = at(t, p); n = [pos[k], pos[k + 1], pos[k + 2]]; len = Math.hypot(n[0], n[1], n[2]) || 1; }
          nrm.set([n[0] / len, n[1] / len, n[2] / len], at(t, p));
        }
      }
      const idx = new Uint32Array(nt * np * 6);
      let k = 0;
      for (let t = 0; t < nt; t++) {
        for (let p = 0; p < np; p++) {
          const a = t * np + p, b = t * np + (p + 1) % np, c = (t + 1) * np + p, d = (t + 1) * np + (p + 1) % np;
          idx.set([a, c, d, a, d, b], k); k += 6;
        }
      }
      const vao = gl.createVertexArray();
      gl.bindVertexArray(vao);
      const b1 = buffer(vao, meshProg, 'a_pos', pos, 3);
      const b2 = buffer(vao, meshProg, 'a_nrm', nrm, 3);
      const ib = gl.createBuffer();
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, idx, gl.STATIC_DRAW);
      gl.bindVertexArray(null);
      meshes.push({ vao, count: idx.length, color: L.color, buffers: [b1, b2, ib] });
    }
    // Guides: the surface circle, the normal, the incident and mirror directions.
    const lp = [], lc = [];
    const seg = (a, b, c) => { lp.push(...a, ...b); lc.push(...c, ...c); };
    const grey = [0.35, 0.4, 0.5];
    for (let i = 0; i < 64; i++) {
      const a = 2 * Math.PI * i / 64, b = 2 * Math.PI * (i + 1) / 64;
      seg(toGl(Math.cos(a), Math.sin(a), 0), toGl(Math.cos(b), Math.sin(b), 0), grey);
      seg(toGl(0.5 * Math.cos(a), 0.5 * Math.sin(a), 0), toGl(0.5 * Math.cos(b), 0.5 * Math.sin(b), 0), [0.25, 0.28, 0.35]);
    }
    seg(toGl(-1.1, 0, 0), toGl(1.1, 0, 0), [0.55, 0.3, 0.3]);
    seg(toGl(0, -1.1, 0), toGl(0, 1.1, 0), [0.3, 0.5, 0.3]);
    seg(toGl(0, 0, 0), toGl(0, 0, 1.1), [0.6, 0.65, 0.8]);
    seg(toGl(0, 0, 0), toGl(1.3 * wi[0], 1.3 * wi[1], 1.3 * wi[2]), [1.0, 0.85, 0.2]);
    seg(toGl(0, 0, 0), toGl(-1.1 * wi[0], -1.1 * wi[1], 1.1 * wi[2]), [0.9, 0.5, 0.2]);
    free(lines);
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const b1 = buffer(vao, lineProg, 'a_pos', new Float32Array(lp), 3);
    const b2 = buffer(vao, lineProg, 'a_col', new Float32Array(lc), 3);
    gl.bindVertexArray(null);
    lines = { vao, count: lp.length / 3, buffers: [b1, b2] };
  }

  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
    return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
  }
  function lookAt(e, c, up) {
    const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    const norm = (a) => { const l = Math.hypot(...a); return [a[0] / l, a[1] / l, a[2] / l]; };
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const z = norm(sub(e, c)), x = norm(cross(up, z)), y = cross(z, x);
    return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, -dot(x, e), -dot(y, e), -dot(z, e), 1];
  }
  function mul(a, b) {
    const o = new Array(16).fill(0);
    for (let i = 0; i < 4; i++) for (let j = 0; j < 4; j++) for (let k = 0; k < 4; k++) o[j * 4 + i] += a[k * 4 + i] * b[j * 4 + k];
    return o;
  }

  function draw() {
    if (!gl) return;
    const eye = [dist * Math.cos(pitch) * Math.sin(yaw), dist * Math.sin(pitch) + 0.3, dist * Math.cos(pitch) * Math.cos(yaw)];
    const mvp = mul(perspective(0.8, canvas.width / canvas.height, 0.05, 50), lookAt(eye, [0, 0.3, 0], [0, 1, 0]));
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(0.063, 0.075, 0.098, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.useProgram(meshProg);
    gl.uniformMatrix4fv(gl.getUniformLocation(meshProg, 'u_mvp'), false, new Float32Array(mvp));
    gl.uniform3fv(gl.getUniformLocation(meshProg, 'u_eye'), new Float32Array(eye));
    for (const m of meshes) {
      gl.uniform3fv(gl.getUniformLocation(meshProg, 'u_color'), new Float32Array(m.color));
      gl.bindVertexArray(m.vao);
      gl.drawElements(gl.TRIANGLES, m.count, gl.UNSIGNED_INT, 0);
    }
    if (lines) {
      gl.useProgram(lineProg);
      gl.uniformMatrix4fv(gl.getUniformLocation(lineProg, 'u_mvp'), false, new Float32Array(mvp));
      gl.bindVertexArray(lines.vao);
      gl.drawArrays(gl.LINES, 0, lines.count);
    }
    gl.bindVertexArray(null);
  }

  // Wait until the GPU (here: SwiftShader) has finished the frame, for the latency measurement.
  function finish() { if (gl) gl.finish(); }

  return { init, setData, draw, finish, error: () => error };
})();
