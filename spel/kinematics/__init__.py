"""Kinematics: pose math (:mod:`frames`), robot models on Pinocchio (:mod:`robot`), inverse kinematics (:mod:`ik`)."""
