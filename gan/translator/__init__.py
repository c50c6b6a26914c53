"""The v1 learned translator (Stage B v1): a two-head U-Net (outline and tone ink) fed the
photo and the Stage A maps, trained as a conditional GAN against 70x70 PatchGAN
discriminators. The shipped checkpoint is ``gan/weights/learned.pt`` (:data:`DEFAULT_MODEL`;
see ``gan/weights/MODEL_CARD.md``); the ``learned`` styles use it.

* :mod:`.nets` — :class:`UNetTranslator`, :class:`PatchDiscriminator`, :func:`init_weights`;
* :mod:`.inputs` — the network input: photo + Stage A maps (:func:`make_input`);
* :mod:`.losses` — GAN (LSGAN / vanilla), balanced BCE, total variation, perceptual (VGG16 or
  discriminator features);
* :mod:`.data` — :class:`CropDataset`, random crops of :class:`gan.Pair` lists (the sources
  are :mod:`gan.datasets`);
* :mod:`.model` — checkpoints (:func:`save_translator`, :func:`load_translator`) and
  :class:`Translator`, the loaded network on photos;
* :mod:`.trainer` — :class:`TrainConfig` and :func:`train` (resume, validation, sample grids,
  DDP): ``sketchify train`` / ``python -m gan.train``.
"""

from __future__ import annotations

from .data import CropDataset
from .inputs import STAGE_A_MAPS, input_channels, make_input, stage_a_maps
from .losses import GANLoss, PerceptualLoss, VGG16Features, balanced_bce, feature_matching_loss, load_vgg16, tv_loss
from .model import DEFAULT_MODEL, Translator, cached_translator, load_translator, save_translator
from .nets import PatchDiscriminator, UNetTranslator, init_weights
from .trainer import TRAIN_HELP, TrainConfig, build_datasets, config_from_args, evaluate_translator, train

__all__ = ["CropDataset", "STAGE_A_MAPS", "input_channels", "make_input", "stage_a_maps", "GANLoss", "PerceptualLoss",
           "VGG16Features", "balanced_bce", "feature_matching_loss", "load_vgg16", "tv_loss", "DEFAULT_MODEL",
           "Translator", "cached_translator", "load_translator", "save_translator", "PatchDiscriminator",
           "UNetTranslator", "init_weights", "TRAIN_HELP", "TrainConfig", "build_datasets", "config_from_args",
           "evaluate_translator", "train"]
