"""The shapes contacts come from: vectors and rotations (geometry.py), convex bodies and their
faces (bodies.py), mesh files read through trimesh (meshes.py), and the planes and fingers that
touch a body in a pose (environment.py)."""
