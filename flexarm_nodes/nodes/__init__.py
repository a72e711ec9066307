"""Thin rclpy nodes: declare/validate parameters, convert messages, call the core, publish."""
