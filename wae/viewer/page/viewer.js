// The motion viewer: plays the page's BVH clips as 3D skeletons, one cell each, on one timeline.
// The page holds everything it needs (three.js, these scripts, the clips), so it opens from file://
// by a double-click: a browser refuses to fetch files or load ES modules there, but it runs inline
// classic scripts. See docs/viewer.md.
(function () {
  'use strict';

  const kObserved = 0x3a6ea5, kPredicted = 0xd0502a;  // skeleton colours; a boundary switches them
  const kBackground = 0xf3f1ec;

  const errors = document.getElementById('errors');
  function fail(message) {
    errors.hidden = false;
    errors.textContent += message + '\n';
  }
  window.addEventListener('error', (e) => fail('error: ' + e.message));

  const layout = JSON.parse(document.getElementById('layout').textContent);
  document.title = layout.title;
  document.getElementById('title').textContent = layout.title;

  const canvas = document.getElementById('canvas');
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true });
  } catch (e) {
    fail('this browser cannot draw WebGL: ' + e.message);
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio);

  // One camera for every cell, so all are seen from the same side and at the same scale; the orbit
  // control turns it. Units are the files' own (ours: millimetres, y up): the camera is placed by the
  // skeletons' size, once they are read.
  const grid = document.getElementById('grid');
  const camera = new THREE.PerspectiveCamera(35, 1, 1, 1000);
  const controls = new THREE.OrbitControls(camera, grid);

  // A cell: its own scene (floor, skeleton) and mixer. The skeleton is moved so that the clip's mean
  // position over the floor is the scene's origin and its lowest joint touches the floor (y = 0).
  const loader = new THREE.BVHLoader();
  const cells = [];
  let frames = 1, frameTime = 0.04, boundary = -1, reach = 0;

  function makeCell(clip, rowElement) {
    const element = document.createElement('div');
    element.className = 'cell';
    const view = document.createElement('div');
    view.className = 'view';
    const label = document.createElement('div');
    label.className = 'label';
    label.textContent = clip.label;
    element.append(view, label);
    rowElement.append(element);

    const text = document.getElementById('bvh-' + clip.bvh).textContent;
    const bvh = loader.parse(text);
    const root = bvh.skeleton.bones[0];
    const size = restReach(bvh.skeleton) || 900;
    reach = Math.max(reach, size);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(kBackground);
    const helper = new THREE.SkeletonHelper(root);
    helper.skeleton = bvh.skeleton;  // lets the mixer bind the tracks' bone names through the helper
    helper.material.vertexColors = false;
    helper.material.color.set(kObserved);
    helper.material.depthTest = true;
    const bones = new THREE.Group();
    bones.add(root);
    scene.add(helper, bones);

    // A dot on every joint: WebGL draws the helper's lines one pixel wide.
    const dots = new THREE.MeshBasicMaterial({ color: kObserved });
    const dot = new THREE.SphereGeometry(size / 40, 10, 6);
    for (const b of bvh.skeleton.bones) b.add(new THREE.Mesh(dot, dots));

    const mixer = new THREE.AnimationMixer(helper);
    mixer.clipAction(bvh.clip).play();
    const track = bvh.clip.tracks.find((t) => t.name === '.bones[' + root.name + '].position');
    if (!track) throw new Error(clip.label + ': the root has no position channels');
    const count = track.times.length;
    const dt = count > 1 ? track.times[1] - track.times[0] : frameTime;
    centre(track, bones, count);
    bones.position.y = -lowestJoint(bvh.skeleton, mixer, count, dt);

    frames = Math.max(frames, count);
    frameTime = dt;
    if (clip.boundary !== undefined && clip.boundary >= 0) boundary = clip.boundary;
    cells.push({ element, view, label, scene, helper, dots, mixer, count, duration: bvh.clip.duration,
                 boundary: clip.boundary === undefined ? -1 : clip.boundary, text: clip.label });
  }

  // The farthest joint from the root in the rest pose: the skeleton's size, whatever the units
  // (about 1,200 in our files' millimetres, to a hand's end).
  function restReach(skeleton) {
    skeleton.bones[0].updateMatrixWorld(true);
    const root = skeleton.bones[0].getWorldPosition(new THREE.Vector3()), p = new THREE.Vector3();
    return Math.max(...skeleton.bones.map((b) => b.getWorldPosition(p).distanceTo(root)));
  }

  function centre(track, bones, count) {
    let x = 0, z = 0;
    for (let f = 0; f < count; ++f) {
      x += track.values[3 * f];
      z += track.values[3 * f + 2];
    }
    bones.position.set(-x / count, 0, -z / count);
  }

  function lowestJoint(skeleton, mixer, count, dt) {
    let low = Infinity;
    const p = new THREE.Vector3();
    for (let f = 0; f < count; f += Math.max(1, Math.floor(count / 10))) {
      mixer.setTime(Math.min(f * dt, (count - 1) * dt - 1e-6));
      skeleton.bones[0].updateMatrixWorld(true);
      for (const b of skeleton.bones) low = Math.min(low, b.getWorldPosition(p).y);
    }
    return low;
  }

  try {
    for (const row of layout.rows) {
      const rowElement = document.createElement('div');
      rowElement.className = 'row';
      const name = document.createElement('div');
      name.className = 'row-label';
      name.textContent = row.label || '';
      rowElement.append(name);
      grid.append(rowElement);
      for (const clip of row.clips) makeCell(clip, rowElement);
    }
  } catch (e) {
    fail('cannot read a clip: ' + e.message);
    return;
  }
  if (!layout.rows.some((r) => r.label)) grid.classList.add('unlabelled');
  camera.position.set(2.0 * reach, 1.15 * reach, 2.8 * reach);
  camera.near = reach / 100;
  camera.far = reach * 100;
  controls.target.set(0, 0.72 * reach, 0);
  controls.update();
  for (const c of cells) c.scene.add(new THREE.GridHelper(5 * reach, 10, 0xb9b3a6, 0xd8d3c8));

  // The cells fill the window's width, or its height when every row then fits on one screen.
  const columns = Math.max(...layout.rows.map((r) => r.clips.length));
  function sizeCells() {
    const header = document.querySelector('header').getBoundingClientRect().height;
    const labels = grid.classList.contains('unlabelled') ? 0 : 138;
    const byWidth = (window.innerWidth - 24 - labels) / columns - 8;
    const byHeight = (window.innerHeight - header - 16) / layout.rows.length - 28;
    const size = Math.max(120, Math.min(byWidth, byHeight, 360));
    document.documentElement.style.setProperty('--cell', Math.floor(size) + 'px');
  }
  sizeCells();
  window.addEventListener('resize', sizeCells);

  // The timeline: frame `frame` (fractional between two frames: the mixer interpolates).
  const slider = document.getElementById('timeline');
  const play = document.getElementById('play');
  const speed = document.getElementById('speed');
  const shown = document.getElementById('frame');
  document.getElementById('frame-count').textContent = String(frames);
  slider.max = String(frames - 1);
  if (boundary >= 0) {
    const mark = document.getElementById('boundary');
    mark.hidden = false;
    mark.style.left = (100 * boundary / Math.max(1, frames - 1)) + '%';
    mark.title = 'the first predicted frame: ' + (boundary + 1);
  }
  // A link may name a moment: view.html#frame=12 starts there, #frame=12&paused holds it.
  const hash = new URLSearchParams(window.location.hash.slice(1));
  let frame = Math.min(Math.max(Number(hash.get('frame')) || 0, 0), frames - 1), playing = !hash.has('paused'), last;
  play.textContent = playing ? 'pause' : 'play';
  slider.addEventListener('input', () => { frame = Number(slider.value); });
  play.addEventListener('click', () => {
    playing = !playing;
    play.textContent = playing ? 'pause' : 'play';
  });
  document.addEventListener('keydown', (e) => {
    if (e.key === ' ' && e.target.tagName !== 'SELECT') { e.preventDefault(); play.click(); }
  });

  function draw(now) {
    if (last !== undefined && playing) frame = (frame + (now - last) / 1000 * Number(speed.value) / frameTime) % frames;
    last = now;
    const whole = Math.floor(frame);
    slider.value = String(whole);
    shown.textContent = String(whole + 1);

    const width = canvas.clientWidth, height = canvas.clientHeight;
    document.body.dataset.viewport = width + 'x' + height;  // with each cell's data-rect, for the browser test
    if (canvas.width !== Math.floor(width * renderer.getPixelRatio()) ||
        canvas.height !== Math.floor(height * renderer.getPixelRatio())) renderer.setSize(width, height, false);
    renderer.setScissorTest(false);
    renderer.setClearColor(0xffffff, 0);
    renderer.clear();
    renderer.setScissorTest(true);
    for (const c of cells) {
      const r = c.view.getBoundingClientRect();
      c.element.dataset.rect = [r.left, r.top, r.width, r.height].map(Math.round).join(',');
      const predicted = c.boundary >= 0 && whole >= c.boundary;
      c.helper.material.color.set(predicted ? kPredicted : kObserved);
      c.dots.color.set(predicted ? kPredicted : kObserved);
      c.label.textContent = c.boundary >= 0 ? c.text + (predicted ? ' · future' : ' · observed') : c.text;
      if (r.bottom < 0 || r.top > height || r.right < 0 || r.left > width) continue;
      const f = Math.min(frame, c.count - 1);
      c.mixer.setTime(Math.min(f * frameTime, c.duration - 1e-6));  // the end would wrap to frame 0
      renderer.setViewport(r.left, height - r.bottom, r.width, r.height);
      renderer.setScissor(r.left, height - r.bottom, r.width, r.height);
      camera.aspect = r.width / r.height;
      camera.updateProjectionMatrix();
      renderer.render(c.scene, camera);
    }
    requestAnimationFrame(draw);
  }
  requestAnimationFrame(draw);
})();
