scene:
  camera: rig/closeup
models:
  rig: {file: rig.gltf, import: {frame_rate: 12.5}}
  box: {primitive: {type: cube}}
entities:
  hero:
    model: rig
    animation: {clip: stand, speed: -0.5, mode: pingpong, start: 1.25, then: {clip: run, at: 2, fade: 0.3, speed: 2, mode: once}}
  runner: {model: rig, animation: walk}
  sword: {model: box, attach: {to: hero, tag: tag_weapon}}
  hat: {model: box, parent: hero, attach: {to: hero, joint: head}}
  ball:
    model: box
    animators:
      - expression: {target: rotate.z, value: "0.5 * abs(cos(2 * t)) + 1"}
      - ballistic: {velocity: [1, 5, 0], acceleration: [0, -10, 0], start: 0.5, ground: -1, restitution: 0.5, max_bounces: 7}
      - ballistic: {}
      - path:
          interpolation: bezier
          orient: along_path
          keys:
            - {time: 0, translate: [0, 0, 0], easing: ease_in, handle_out: [1, 0, 0]}
            - {time: 1, translate: [2, 0, 0], easing: ease_in_out, handle_in: [0, 1, 0], handle_out: [0, 0, 1]}
            - {time: 2, translate: [4, 0, 0]}
