# Motion keys gone wrong: every later stage has something to say.
scene: {camera: sied}
cameras: {side: {}, front: {default: true}}
models:
  rig: {file: rig.gltf, import: {frame_rate: 0}}
entities:
  a: {model: rig, attach: {to: b, joint: j}, animation: {clip: run, then: {clip: walk, at: -1, fade: -2}}}
  b: {model: rig, parent: c, attach: {to: a, tag: t}}
  c:
    rotate: {quaternion: [0, 0, 0, 1]}
    animators:
      - expression: {target: rotate.x, value: '1 / (2 - 2) + ''x'' $'}
      - expression:
          target: translate.y
          value: "0.5\t* abs(cos(2 * t)
            + sinn(t)"
      - expression: {target: scale.z, value: |-
          ((((((((((((((((((((((((((((((((((t))))))))))))))))))))))))))))))))))
          }
      - ballistic: {ground: 0, acceleration: [0, 1, 0], restitution: 2, max_bounces: -1}
      - path: {orient: along_path, interpolation: step, keys: [{time: 0, rotate: [0, 1, 0], handle_in: [1, 0, 0], easing: ease_in}]}
