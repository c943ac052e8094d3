# scaling_nodes — how do bytes per node, delivery and multi-camera identity scale with the
# size of a drone swarm on range-limited, multi-hop radio?
#
# The drone_swarm scenario (range links, duty-cycled windows, time-based Gilbert-Elliott loss,
# flooding with hop limit 3, two ground robots and a relay) with 4, 8, 12, 16 and 20 drones on
# the same 22 m patrol circle, for two sharing policies, shortened to 60 s:
# 5 swarm sizes x 2 policies x 5 seeds = 50 runs.
#
#     simnet sweep scenarios/sweeps/scaling_nodes.yaml --dry-run
#     simnet sweep scenarios/sweeps/scaling_nodes.yaml --export
#     simnet plot sweeps/scaling_nodes --x variant --y bytes_per_node_s --hue fusion.policy
name: scaling_nodes
base: ../drone_swarm.yaml
set:
  duration: 60
grid:
  fusion.policy: [mean, orientation]
seeds: 5
variants:
  drones04:
    sensors:
      - id: drone00
        platform:
          kind: drone
          pose: {x: 62.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[70.0, 40.0], [62.0, 48.0], [54.0, 40.0], [62.0, 32.0]], speed: 3.00}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone01
        platform:
          kind: drone
          pose: {x: 40.0, y: 54.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[48.0, 62.0], [40.0, 70.0], [32.0, 62.0], [40.0, 54.0]], speed: 3.50}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone02
        platform:
          kind: drone
          pose: {x: 18.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[26.0, 40.0], [18.0, 48.0], [10.0, 40.0], [18.0, 32.0]], speed: 4.00}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone03
        platform:
          kind: drone
          pose: {x: 40.0, y: 10.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[48.0, 18.0], [40.0, 26.0], [32.0, 18.0], [40.0, 10.0]], speed: 4.50}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: robot_a
        platform:
          kind: robot
          pose: {x: 5, y: 5, z: 1.2, yaw: 0, pitch: -5}
          mobility: {kind: waypoints, waypoints: [[35, 5], [35, 35], [5, 35]], speed: 1.0}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 70}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: robot_b
        platform:
          kind: robot
          pose: {x: 75, y: 75, z: 1.2, yaw: 0, pitch: -5}
          mobility: {kind: waypoints, waypoints: [[45, 75], [45, 45], [75, 45]], speed: 1.0}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 70}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: relay
        platform:
          kind: mast
          pose: {x: 40, y: 40, z: 10, yaw: 45, pitch: -35}
        camera: {fps: 5, width: 960, height: 720, hfov: 90}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  drones08:
    sensors:
      - id: drone00
        platform:
          kind: drone
          pose: {x: 62.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[70.0, 40.0], [62.0, 48.0], [54.0, 40.0], [62.0, 32.0]], speed: 3.00}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone01
        platform:
          kind: drone
          pose: {x: 55.6, y: 47.6, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[63.6, 55.6], [55.6, 63.6], [47.6, 55.6], [55.6, 47.6]], speed: 3.21}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone02
        platform:
          kind: drone
          pose: {x: 40.0, y: 54.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[48.0, 62.0], [40.0, 70.0], [32.0, 62.0], [40.0, 54.0]], speed: 3.43}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone03
        platform:
          kind: drone
          pose: {x: 24.4, y: 47.6, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[32.4, 55.6], [24.4, 63.6], [16.4, 55.6], [24.4, 47.6]], speed: 3.64}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone04
        platform:
          kind: drone
          pose: {x: 18.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[26.0, 40.0], [18.0, 48.0], [10.0, 40.0], [18.0, 32.0]], speed: 3.86}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone05
        platform:
          kind: drone
          pose: {x: 24.4, y: 16.4, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[32.4, 24.4], [24.4, 32.4], [16.4, 24.4], [24.4, 16.4]], speed: 4.07}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone06
        platform:
          kind: drone
          pose: {x: 40.0, y: 10.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[48.0, 18.0], [40.0, 26.0], [32.0, 18.0], [40.0, 10.0]], speed: 4.29}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone07
        platform:
          kind: drone
          pose: {x: 55.6, y: 16.4, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[63.6, 24.4], [55.6, 32.4], [47.6, 24.4], [55.6, 16.4]], speed: 4.50}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: robot_a
        platform:
          kind: robot
          pose: {x: 5, y: 5, z: 1.2, yaw: 0, pitch: -5}
          mobility: {kind: waypoints, waypoints: [[35, 5], [35, 35], [5, 35]], speed: 1.0}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 70}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: robot_b
        platform:
          kind: robot
          pose: {x: 75, y: 75, z: 1.2, yaw: 0, pitch: -5}
          mobility: {kind: waypoints, waypoints: [[45, 75], [45, 45], [75, 45]], speed: 1.0}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 70}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: relay
        platform:
          kind: mast
          pose: {x: 40, y: 40, z: 10, yaw: 45, pitch: -35}
        camera: {fps: 5, width: 960, height: 720, hfov: 90}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  drones12:
    sensors:
      - id: drone00
        platform:
          kind: drone
          pose: {x: 62.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[70.0, 40.0], [62.0, 48.0], [54.0, 40.0], [62.0, 32.0]], speed: 3.00}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone01
        platform:
          kind: drone
          pose: {x: 59.1, y: 43.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[67.1, 51.0], [59.1, 59.0], [51.1, 51.0], [59.1, 43.0]], speed: 3.14}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone02
        platform:
          kind: drone
          pose: {x: 51.0, y: 51.1, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[59.0, 59.1], [51.0, 67.1], [43.0, 59.1], [51.0, 51.1]], speed: 3.27}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone03
        platform:
          kind: drone
          pose: {x: 40.0, y: 54.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[48.0, 62.0], [40.0, 70.0], [32.0, 62.0], [40.0, 54.0]], speed: 3.41}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone04
        platform:
          kind: drone
          pose: {x: 29.0, y: 51.1, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[37.0, 59.1], [29.0, 67.1], [21.0, 59.1], [29.0, 51.1]], speed: 3.55}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone05
        platform:
          kind: drone
          pose: {x: 20.9, y: 43.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[28.9, 51.0], [20.9, 59.0], [12.9, 51.0], [20.9, 43.0]], speed: 3.68}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone06
        platform:
          kind: drone
          pose: {x: 18.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[26.0, 40.0], [18.0, 48.0], [10.0, 40.0], [18.0, 32.0]], speed: 3.82}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone07
        platform:
          kind: drone
          pose: {x: 20.9, y: 21.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[28.9, 29.0], [20.9, 37.0], [12.9, 29.0], [20.9, 21.0]], speed: 3.95}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone08
        platform:
          kind: drone
          pose: {x: 29.0, y: 12.9, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[37.0, 20.9], [29.0, 28.9], [21.0, 20.9], [29.0, 12.9]], speed: 4.09}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone09
        platform:
          kind: drone
          pose: {x: 40.0, y: 10.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[48.0, 18.0], [40.0, 26.0], [32.0, 18.0], [40.0, 10.0]], speed: 4.23}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone10
        platform:
          kind: drone
          pose: {x: 51.0, y: 12.9, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[59.0, 20.9], [51.0, 28.9], [43.0, 20.9], [51.0, 12.9]], speed: 4.36}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone11
        platform:
          kind: drone
          pose: {x: 59.1, y: 21.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[67.1, 29.0], [59.1, 37.0], [51.1, 29.0], [59.1, 21.0]], speed: 4.50}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: robot_a
        platform:
          kind: robot
          pose: {x: 5, y: 5, z: 1.2, yaw: 0, pitch: -5}
          mobility: {kind: waypoints, waypoints: [[35, 5], [35, 35], [5, 35]], speed: 1.0}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 70}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: robot_b
        platform:
          kind: robot
          pose: {x: 75, y: 75, z: 1.2, yaw: 0, pitch: -5}
          mobility: {kind: waypoints, waypoints: [[45, 75], [45, 45], [75, 45]], speed: 1.0}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 70}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: relay
        platform:
          kind: mast
          pose: {x: 40, y: 40, z: 10, yaw: 45, pitch: -35}
        camera: {fps: 5, width: 960, height: 720, hfov: 90}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  drones16:
    sensors:
      - id: drone00
        platform:
          kind: drone
          pose: {x: 62.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[70.0, 40.0], [62.0, 48.0], [54.0, 40.0], [62.0, 32.0]], speed: 3.00}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone01
        platform:
          kind: drone
          pose: {x: 60.3, y: 40.4, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[68.3, 48.4], [60.3, 56.4], [52.3, 48.4], [60.3, 40.4]], speed: 3.10}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone02
        platform:
          kind: drone
          pose: {x: 55.6, y: 47.6, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[63.6, 55.6], [55.6, 63.6], [47.6, 55.6], [55.6, 47.6]], speed: 3.20}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone03
        platform:
          kind: drone
          pose: {x: 48.4, y: 52.3, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[56.4, 60.3], [48.4, 68.3], [40.4, 60.3], [48.4, 52.3]], speed: 3.30}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone04
        platform:
          kind: drone
          pose: {x: 40.0, y: 54.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[48.0, 62.0], [40.0, 70.0], [32.0, 62.0], [40.0, 54.0]], speed: 3.40}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone05
        platform:
          kind: drone
          pose: {x: 31.6, y: 52.3, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[39.6, 60.3], [31.6, 68.3], [23.6, 60.3], [31.6, 52.3]], speed: 3.50}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone06
        platform:
          kind: drone
          pose: {x: 24.4, y: 47.6, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[32.4, 55.6], [24.4, 63.6], [16.4, 55.6], [24.4, 47.6]], speed: 3.60}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone07
        platform:
          kind: drone
          pose: {x: 19.7, y: 40.4, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[27.7, 48.4], [19.7, 56.4], [11.7, 48.4], [19.7, 40.4]], speed: 3.70}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone08
        platform:
          kind: drone
          pose: {x: 18.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[26.0, 40.0], [18.0, 48.0], [10.0, 40.0], [18.0, 32.0]], speed: 3.80}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone09
        platform:
          kind: drone
          pose: {x: 19.7, y: 23.6, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[27.7, 31.6], [19.7, 39.6], [11.7, 31.6], [19.7, 23.6]], speed: 3.90}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone10
        platform:
          kind: drone
          pose: {x: 24.4, y: 16.4, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[32.4, 24.4], [24.4, 32.4], [16.4, 24.4], [24.4, 16.4]], speed: 4.00}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone11
        platform:
          kind: drone
          pose: {x: 31.6, y: 11.7, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[39.6, 19.7], [31.6, 27.7], [23.6, 19.7], [31.6, 11.7]], speed: 4.10}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone12
        platform:
          kind: drone
          pose: {x: 40.0, y: 10.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[48.0, 18.0], [40.0, 26.0], [32.0, 18.0], [40.0, 10.0]], speed: 4.20}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone13
        platform:
          kind: drone
          pose: {x: 48.4, y: 11.7, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[56.4, 19.7], [48.4, 27.7], [40.4, 19.7], [48.4, 11.7]], speed: 4.30}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone14
        platform:
          kind: drone
          pose: {x: 55.6, y: 16.4, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[63.6, 24.4], [55.6, 32.4], [47.6, 24.4], [55.6, 16.4]], speed: 4.40}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone15
        platform:
          kind: drone
          pose: {x: 60.3, y: 23.6, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[68.3, 31.6], [60.3, 39.6], [52.3, 31.6], [60.3, 23.6]], speed: 4.50}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: robot_a
        platform:
          kind: robot
          pose: {x: 5, y: 5, z: 1.2, yaw: 0, pitch: -5}
          mobility: {kind: waypoints, waypoints: [[35, 5], [35, 35], [5, 35]], speed: 1.0}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 70}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: robot_b
        platform:
          kind: robot
          pose: {x: 75, y: 75, z: 1.2, yaw: 0, pitch: -5}
          mobility: {kind: waypoints, waypoints: [[45, 75], [45, 45], [75, 45]], speed: 1.0}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 70}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: relay
        platform:
          kind: mast
          pose: {x: 40, y: 40, z: 10, yaw: 45, pitch: -35}
        camera: {fps: 5, width: 960, height: 720, hfov: 90}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
  drones20:
    sensors:
      - id: drone00
        platform:
          kind: drone
          pose: {x: 62.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[70.0, 40.0], [62.0, 48.0], [54.0, 40.0], [62.0, 32.0]], speed: 3.00}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone01
        platform:
          kind: drone
          pose: {x: 60.9, y: 38.8, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[68.9, 46.8], [60.9, 54.8], [52.9, 46.8], [60.9, 38.8]], speed: 3.08}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone02
        platform:
          kind: drone
          pose: {x: 57.8, y: 44.9, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[65.8, 52.9], [57.8, 60.9], [49.8, 52.9], [57.8, 44.9]], speed: 3.16}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone03
        platform:
          kind: drone
          pose: {x: 52.9, y: 49.8, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[60.9, 57.8], [52.9, 65.8], [44.9, 57.8], [52.9, 49.8]], speed: 3.24}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone04
        platform:
          kind: drone
          pose: {x: 46.8, y: 52.9, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[54.8, 60.9], [46.8, 68.9], [38.8, 60.9], [46.8, 52.9]], speed: 3.32}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone05
        platform:
          kind: drone
          pose: {x: 40.0, y: 54.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[48.0, 62.0], [40.0, 70.0], [32.0, 62.0], [40.0, 54.0]], speed: 3.39}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone06
        platform:
          kind: drone
          pose: {x: 33.2, y: 52.9, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[41.2, 60.9], [33.2, 68.9], [25.2, 60.9], [33.2, 52.9]], speed: 3.47}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone07
        platform:
          kind: drone
          pose: {x: 27.1, y: 49.8, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[35.1, 57.8], [27.1, 65.8], [19.1, 57.8], [27.1, 49.8]], speed: 3.55}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone08
        platform:
          kind: drone
          pose: {x: 22.2, y: 44.9, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[30.2, 52.9], [22.2, 60.9], [14.2, 52.9], [22.2, 44.9]], speed: 3.63}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone09
        platform:
          kind: drone
          pose: {x: 19.1, y: 38.8, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[27.1, 46.8], [19.1, 54.8], [11.1, 46.8], [19.1, 38.8]], speed: 3.71}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone10
        platform:
          kind: drone
          pose: {x: 18.0, y: 32.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[26.0, 40.0], [18.0, 48.0], [10.0, 40.0], [18.0, 32.0]], speed: 3.79}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone11
        platform:
          kind: drone
          pose: {x: 19.1, y: 25.2, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[27.1, 33.2], [19.1, 41.2], [11.1, 33.2], [19.1, 25.2]], speed: 3.87}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone12
        platform:
          kind: drone
          pose: {x: 22.2, y: 19.1, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[30.2, 27.1], [22.2, 35.1], [14.2, 27.1], [22.2, 19.1]], speed: 3.95}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone13
        platform:
          kind: drone
          pose: {x: 27.1, y: 14.2, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[35.1, 22.2], [27.1, 30.2], [19.1, 22.2], [27.1, 14.2]], speed: 4.03}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone14
        platform:
          kind: drone
          pose: {x: 33.2, y: 11.1, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[41.2, 19.1], [33.2, 27.1], [25.2, 19.1], [33.2, 11.1]], speed: 4.11}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone15
        platform:
          kind: drone
          pose: {x: 40.0, y: 10.0, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[48.0, 18.0], [40.0, 26.0], [32.0, 18.0], [40.0, 10.0]], speed: 4.18}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone16
        platform:
          kind: drone
          pose: {x: 46.8, y: 11.1, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[54.8, 19.1], [46.8, 27.1], [38.8, 19.1], [46.8, 11.1]], speed: 4.26}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone17
        platform:
          kind: drone
          pose: {x: 52.9, y: 14.2, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[60.9, 22.2], [52.9, 30.2], [44.9, 22.2], [52.9, 14.2]], speed: 4.34}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone18
        platform:
          kind: drone
          pose: {x: 57.8, y: 19.1, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[65.8, 27.1], [57.8, 35.1], [49.8, 27.1], [57.8, 19.1]], speed: 4.42}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: drone19
        platform:
          kind: drone
          pose: {x: 60.9, y: 25.2, z: 18, yaw: 0, pitch: -55}
          mobility: {kind: waypoints, waypoints: [[68.9, 33.2], [60.9, 41.2], [52.9, 33.2], [60.9, 25.2]], speed: 4.50}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 80}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: robot_a
        platform:
          kind: robot
          pose: {x: 5, y: 5, z: 1.2, yaw: 0, pitch: -5}
          mobility: {kind: waypoints, waypoints: [[35, 5], [35, 35], [5, 35]], speed: 1.0}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 70}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: robot_b
        platform:
          kind: robot
          pose: {x: 75, y: 75, z: 1.2, yaw: 0, pitch: -5}
          mobility: {kind: waypoints, waypoints: [[45, 75], [45, 45], [75, 45]], speed: 1.0}
          yaw_follows_heading: true
        camera: {fps: 5, width: 960, height: 720, hfov: 70}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
      - id: relay
        platform:
          kind: mast
          pose: {x: 40, y: 40, z: 10, yaw: 45, pitch: -35}
        camera: {fps: 5, width: 960, height: 720, hfov: 90}
        detector: {p_detect: 0.9, box_noise: 0.05, clutter_rate: 0.3}
