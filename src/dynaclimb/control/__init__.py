"""Control: what a controller of the climb sees and decides, leap by leap.

:mod:`dynaclimb.control.sensing` turns the robot's pose into a fixed-size vector of the
walls and pegs ahead of it, in the frame of gravity (pure geometry, no dynamics), the
observation a controller or a Gymnasium environment reads once per leap.  This package
imports nothing heavy: import its modules where they are used.
"""
