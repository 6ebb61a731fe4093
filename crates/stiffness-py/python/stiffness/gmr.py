"""Gaussian mixture regression (the gmr package's ``GMM.predict``)."""

from ._native import gmr_predict as predict

__all__ = ["predict"]
