"""What a camera reports: projection, occlusion, detector, keypoints, appearance."""
