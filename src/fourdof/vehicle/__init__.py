"""The vehicle file and the vehicle object."""

from .model import Aero, AntiRollBar, Axle, BumpStop, MassProperties, Spring, Steering, Vehicle

__all__ = ["Aero", "AntiRollBar", "Axle", "BumpStop", "MassProperties", "Spring", "Steering",
           "Vehicle"]
