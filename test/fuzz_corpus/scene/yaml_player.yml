image_size: [1920, 1080]
camera:
  intrinsics: per_keyframe
  keyframes:
    - { frame: 1, fx: 3000, fy: 3000, cx: 960, cy: 540, rvec: [1.9, 0.1, -0.2], tvec: [-3, 1, 60] }
players:
  - id: keeper
    stature: 1.9
    keyframes:
      - frame: 1
        keypoints: { pelvis: [960, 600], l_knee: [950, 650], l_hip: [955, 600] }
        depth_hints: { l_knee: 1 }
        contacts: [l_ankle]
