"""The operator console: a web page served by the robot's computer (``lightgrasp console``).

:mod:`lightgrasp.console.session` owns the world or devices and the task in one robot
thread; :mod:`lightgrasp.console.app` is the FastAPI app (needs the ``console`` extra).
"""
