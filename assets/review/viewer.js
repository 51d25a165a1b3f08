// The review page's 3D view: the fragments of window.SKULLCUT_REVIEW (review-data.js) drawn with
// three.js (three.iife.min.js beside the page, window.THREE), their landmarks as labelled spheres.
// Plain scripts, no modules and no fetch, so the page opens from file:// in any browser, offline.
// Drag to turn, wheel to zoom. When it has drawn, #view gets data-drawn-triangles.
(function () {
  'use strict';
  const data = window.SKULLCUT_REVIEW;
  const canvas = document.getElementById('view');
  const status = document.getElementById('view-status');
  const say = (text) => { status.textContent = text; };
  if (!data) return say('review-data.js is missing: the 3D view cannot be drawn.');
  if (!window.THREE) return say('three.iife.min.js is missing: the 3D view cannot be drawn.');
  const T = window.THREE;

  function bytesOf(base64) {
    const s = atob(base64), out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
    return out.buffer;
  }

  let renderer;
  try {
    renderer = new T.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    return say('This browser has no WebGL: the 3D view cannot be drawn (' + e.message + ').');
  }
  renderer.setPixelRatio(1);
  renderer.setSize(canvas.clientWidth || 800, canvas.clientHeight || 500, false);
  renderer.setClearColor(0x20242b);

  const scene = new T.Scene();
  scene.add(new T.HemisphereLight(0xffffff, 0x404040, 1.6));
  const box = new T.Box3();
  for (const f of data.fragments) {
    if (!f.visible) continue;
    const g = new T.BufferGeometry();
    g.setAttribute('position', new T.BufferAttribute(new Float32Array(bytesOf(f.positions)), 3));
    g.setIndex(new T.BufferAttribute(new Uint32Array(bytesOf(f.indices)), 1));
    g.computeVertexNormals();
    const m = new T.Mesh(g, new T.MeshLambertMaterial({ color: new T.Color(f.colour[0], f.colour[1], f.colour[2]) }));
    m.name = f.name;
    m.quaternion.set(f.rotation[0], f.rotation[1], f.rotation[2], f.rotation[3]);
    m.position.set(f.translation[0], f.translation[1], f.translation[2]);
    m.updateMatrixWorld(true);
    box.expandByObject(m);
    scene.add(m);
  }
  if (box.isEmpty()) return say('The scene has no visible fragment.');
  const centre = box.getCenter(new T.Vector3());
  const radius = box.getSize(new T.Vector3()).length() / 2;

  function label(text) {
    const c = document.createElement('canvas');
    c.width = 256, c.height = 64;
    const ctx = c.getContext('2d');
    ctx.font = 'bold 36px sans-serif';
    ctx.fillStyle = '#ffd84a';
    ctx.fillText(text, 4, 44);
    const sprite = new T.Sprite(new T.SpriteMaterial({ map: new T.CanvasTexture(c), depthTest: false }));
    sprite.scale.set(radius * 0.24, radius * 0.06, 1);
    sprite.center.set(0, 0);
    return sprite;
  }
  const ball = new T.SphereGeometry(radius * 0.02, 16, 12);
  const ballMaterial = new T.MeshBasicMaterial({ color: 0xe8412c });
  for (const l of data.landmarks) {
    const p = new T.Vector3(l.point[0], l.point[1], l.point[2]);
    const s = new T.Mesh(ball, ballMaterial);
    s.position.copy(p);
    scene.add(s);
    const t = label(l.name);
    t.position.copy(p);
    scene.add(t);
  }

  // The camera looks at the face from the front-left, superior up (the volume's LPS axes).
  const camera = new T.PerspectiveCamera(30, canvas.width / canvas.height, radius * 0.05, radius * 20);
  camera.up.set(0, 0, 1);
  const light = new T.DirectionalLight(0xffffff, 1.4);
  scene.add(light);
  let azimuth = -0.6, elevation = 0.25, distance = 0.95 * radius / Math.sin(Math.PI * 15 / 180);
  function draw() {
    const d = new T.Vector3(Math.sin(azimuth) * Math.cos(elevation), -Math.cos(azimuth) * Math.cos(elevation), Math.sin(elevation));
    camera.position.copy(centre).addScaledVector(d, distance);
    camera.lookAt(centre);
    light.position.copy(camera.position);
    renderer.render(scene, camera);
    canvas.setAttribute('data-drawn-triangles', String(renderer.info.render.triangles));
  }
  let dragging = null;
  canvas.addEventListener('pointerdown', (e) => { dragging = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointerup', () => { dragging = null; });
  canvas.addEventListener('pointermove', (e) => {
    if (!dragging) return;
    azimuth -= (e.clientX - dragging[0]) * 0.01;
    elevation = Math.max(-1.5, Math.min(1.5, elevation + (e.clientY - dragging[1]) * 0.01));
    dragging = [e.clientX, e.clientY];
    draw();
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    distance *= e.deltaY > 0 ? 1.1 : 1 / 1.1;
    draw();
  }, { passive: false });
  draw();
  say(data.fragments.length + ' fragments, ' + data.landmarks.length + ' landmarks. Drag to turn, wheel to zoom.');
})();
