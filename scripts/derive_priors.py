#!/usr/bin/env python
"""Derive ``plugins/simulator/data/priors.json`` (room -> receptacle -> object priors).

Facts are counted from three public sources (see plugins/simulator/data/PROVENANCE.md):

* bddl (MIT), installed in the venv:
  - ``generated_data/combined_room_object_list.json``: the furniture inventories of the
    iGibson / OmniGibson house scenes (``*_int``, ``house_*``), per room;
  - ``activity_definitions/*/problem*.bddl``: BEHAVIOR activity definitions; every
    ``(inroom R room)`` fact names a receptacle's room, and every ``(inside o R)`` /
    ``(ontop o R)`` fact (initial and goal states) an object's placement on or in it.
* procthor (Apache-2.0) ``databases/receptacles.json`` (AI2-THOR receptacle -> object
  counts) and ``databases/placement-annotations.json`` (per-room-type 0/1/2 flags).
  Not a dependency: fetch it once with
  ``pip download --no-deps procthor -d /tmp/procthor && unzip -q /tmp/procthor/*.whl -d /tmp/procthor``
  and pass ``--procthor /tmp/procthor/procthor/databases``.

The vocabulary (room types with size ranges, receptacle geometry and articulation,
object sizes, and the source-name -> our-name aliases) is written here by hand: those
are design decisions, not counted facts. Run:

    python scripts/derive_priors.py --procthor /tmp/procthor/procthor/databases
"""

from __future__ import annotations

import argparse
import collections
import glob
import json
import os
import re
import sys
from pathlib import Path

# --------------------------------------------------------------------------------------
# Vocabulary (hand-set design decisions)
# --------------------------------------------------------------------------------------

#: room type -> interior side range (m). Areas follow from typical apartment plans.
ROOM_TYPES: dict[str, dict] = {
    "kitchen": {"side": [2.8, 4.6]},
    "living_room": {"side": [3.8, 6.0]},
    "dining_room": {"side": [3.0, 4.8]},
    "bedroom": {"side": [3.0, 4.6]},
    "childs_room": {"side": [2.8, 4.0]},
    "bathroom": {"side": [2.2, 3.2]},
    "corridor": {"side": [1.3, 1.3]},  # width; the length is set by the plan
    "closet": {"side": [2.0, 2.6]},
    "storage_room": {"side": [2.2, 3.0]},
    "utility_room": {"side": [2.4, 3.2]},
    "pantry_room": {"side": [2.0, 2.8]},
    "private_office": {"side": [2.8, 4.0]},
    "playroom": {"side": [3.2, 4.6]},
    "television_room": {"side": [3.4, 4.8]},
    "exercise_room": {"side": [3.2, 4.6]},
    "garage": {"side": [3.6, 5.6]},
    "entryway": {"side": [2.2, 3.2]},
    "staircase": {"side": [2.2, 3.0]},
    "empty_room": {"side": [2.6, 3.8]},
}

#: receptacle -> geometry/articulation. size = [width, depth, height] (m).
#: on_rate / inside_rate: mean objects on the top surface / per compartment (Poisson).
R, P = "revolute", "prismatic"
RECEPTACLES: dict[str, dict] = {
    # articulated closed containers (revolute doors)
    "cabinet": dict(art=R, parts=2, interior=True, size=[0.8, 0.55, 0.9], on=1.2, inside=1.6),
    "wardrobe": dict(art=R, parts=2, interior=True, size=[1.0, 0.6, 1.9], on=0.0, inside=2.0),
    "fridge": dict(art=R, parts=1, interior=True, size=[0.7, 0.7, 1.75], on=0.0, inside=2.5),
    "dishwasher": dict(art=R, parts=1, interior=True, size=[0.6, 0.6, 0.85], on=0.3, inside=1.5),
    "oven": dict(art=R, parts=1, interior=True, size=[0.6, 0.6, 0.9], on=0.8, inside=1.0),
    "washer": dict(art=R, parts=1, interior=True, size=[0.6, 0.6, 0.85], on=0.6, inside=1.2),
    "clothes_dryer": dict(art=R, parts=1, interior=True, size=[0.6, 0.6, 0.85], on=0.5, inside=1.2),
    "bathroom_cabinet": dict(art=R, parts=2, interior=True, size=[0.8, 0.45, 0.85], on=1.2, inside=1.5),
    "sideboard": dict(art=R, parts=2, interior=True, size=[1.4, 0.45, 0.85], on=1.2, inside=1.5),
    "tv_stand": dict(art=R, parts=2, interior=True, size=[1.4, 0.45, 0.55], on=0.8, inside=1.0),
    "shoe_cabinet": dict(art=R, parts=2, interior=True, size=[0.9, 0.35, 1.0], on=1.0, inside=1.5),
    "storage_cabinet": dict(art=R, parts=2, interior=True, size=[0.9, 0.5, 1.6], on=0.0, inside=2.0),
    "chest": dict(art=R, parts=1, interior=True, size=[1.0, 0.5, 0.55], on=0.8, inside=1.2),
    # articulated closed containers (prismatic drawers)
    "dresser": dict(art=P, parts=3, interior=True, size=[1.2, 0.5, 0.85], on=1.2, inside=0.8),
    "nightstand": dict(art=P, parts=2, interior=True, size=[0.5, 0.4, 0.6], on=1.0, inside=0.6),
    "kitchen_drawers": dict(art=P, parts=3, interior=True, size=[0.6, 0.55, 0.9], on=1.0, inside=0.8),
    "filing_cabinet": dict(art=P, parts=3, interior=True, size=[0.5, 0.6, 1.0], on=0.6, inside=0.6),
    "tool_chest": dict(art=P, parts=3, interior=True, size=[0.7, 0.45, 0.95], on=0.8, inside=0.8),
    # fixed receptacles (objects on the top surface)
    "countertop": dict(art=None, parts=0, interior=False, size=[1.6, 0.6, 0.9], on=2.5),
    "sink": dict(art=None, parts=0, interior=False, size=[1.0, 0.6, 0.9], on=1.2),
    "stove": dict(art=None, parts=0, interior=False, size=[0.6, 0.6, 0.9], on=0.8),
    "dining_table": dict(art=None, parts=0, interior=False, size=[1.6, 0.9, 0.75], on=2.5, wall=False),
    "breakfast_table": dict(art=None, parts=0, interior=False, size=[1.0, 0.8, 0.75], on=1.8),
    "coffee_table": dict(art=None, parts=0, interior=False, size=[1.1, 0.6, 0.45], on=1.8),
    "side_table": dict(art=None, parts=0, interior=False, size=[0.5, 0.5, 0.6], on=1.0),
    "console_table": dict(art=None, parts=0, interior=False, size=[1.2, 0.4, 0.8], on=1.5),
    "desk": dict(art=None, parts=0, interior=False, size=[1.3, 0.7, 0.75], on=2.0),
    "workbench": dict(art=None, parts=0, interior=False, size=[1.6, 0.7, 0.9], on=2.0),
    "bed": dict(art=None, parts=0, interior=False, size=[1.6, 2.0, 0.55], on=1.2),
    "sofa": dict(art=None, parts=0, interior=False, size=[2.0, 0.9, 0.8], on=1.0),
    "armchair": dict(art=None, parts=0, interior=False, size=[0.85, 0.85, 0.85], on=0.4),
    "ottoman": dict(art=None, parts=0, interior=False, size=[0.6, 0.6, 0.45], on=0.5),
    "bookcase": dict(art=None, parts=0, interior=False, size=[1.0, 0.4, 1.1], on=1.8),
    "shelving_unit": dict(art=None, parts=0, interior=False, size=[1.0, 0.45, 1.0], on=1.8),
    "toilet": dict(art=None, parts=0, interior=False, size=[0.45, 0.7, 0.75], on=0.4),
    "bathtub": dict(art=None, parts=0, interior=False, size=[0.8, 1.7, 0.55], on=0.5),
    "piano": dict(art=None, parts=0, interior=False, size=[1.5, 0.6, 1.1], on=0.8),
    # plain furniture: obstacles, hold nothing
    "chair": dict(art=None, parts=0, interior=False, size=[0.45, 0.5, 0.9], on=0.0, kind="furniture"),
    "floor_lamp": dict(art=None, parts=0, interior=False, size=[0.4, 0.4, 1.6], on=0.0, kind="furniture"),
    "pot_plant": dict(art=None, parts=0, interior=False, size=[0.45, 0.45, 1.0], on=0.0, kind="furniture"),
    "shower_stall": dict(art=None, parts=0, interior=False, size=[0.9, 0.9, 2.0], on=0.0, kind="furniture"),
    "treadmill": dict(art=None, parts=0, interior=False, size=[0.8, 1.8, 1.3], on=0.0, kind="furniture"),
    "car": dict(art=None, parts=0, interior=False, size=[1.8, 4.3, 1.45], on=0.0, kind="furniture"),
    "crib": dict(art=None, parts=0, interior=False, size=[0.7, 1.3, 0.9], on=0.0, kind="furniture"),
    "trash_can": dict(art=None, parts=0, interior=False, size=[0.35, 0.35, 0.6], on=0.0, kind="furniture"),
}

#: object -> [x, y, z] box size (m), then aliases in the sources (bddl synset stems and
#: AI2-THOR type names) that count as this object.
OBJECTS: dict[str, tuple[list[float], list[str]]] = {
    # kitchenware
    "bowl": ([0.16, 0.16, 0.07], ["bowl", "Bowl", "mixing_bowl"]),
    "plate": ([0.24, 0.24, 0.03], ["plate", "Plate", "platter"]),
    "mug": ([0.09, 0.09, 0.1], ["mug", "Mug"]),
    "cup": ([0.08, 0.08, 0.1], ["cup", "Cup", "dixie_cup", "teacup"]),
    "wine_glass": ([0.08, 0.08, 0.18], ["wineglass"]),
    "water_glass": ([0.07, 0.07, 0.12], ["water_glass", "beer_glass", "shot_glass"]),
    "fork": ([0.03, 0.19, 0.02], ["tablefork", "Fork"]),
    "spoon": ([0.04, 0.18, 0.02], ["tablespoon", "teaspoon", "Spoon", "wooden_spoon"]),
    "knife": ([0.03, 0.25, 0.02], ["table_knife", "carving_knife", "Knife", "ButterKnife", "parer"]),
    "spatula": ([0.08, 0.3, 0.03], ["spatula", "Spatula"]),
    "ladle": ([0.09, 0.3, 0.06], ["soup_ladle", "Ladle"]),
    "frying_pan": ([0.28, 0.28, 0.06], ["frying_pan", "Pan", "wok"]),
    "pot": ([0.24, 0.24, 0.16], ["stockpot", "saucepot", "pot", "Pot", "saucepan", "casserole", "dutch_oven"]),
    "kettle": ([0.2, 0.16, 0.22], ["Kettle", "electric_kettle", "teakettle"]),
    "chopping_board": ([0.35, 0.25, 0.02], ["chopping_board"]),
    "baking_sheet": ([0.4, 0.3, 0.02], ["cookie_sheet"]),
    "tupperware": ([0.18, 0.12, 0.08], ["tupperware"]),
    "jar": ([0.09, 0.09, 0.13], ["mason_jar", "hingeless_jar", "hinged_jar", "honey__jar", "baking_powder__jar",
                                 "cocoa_powder__jar", "jar__of__spaghetti_sauce", "sodium_carbonate__jar"]),
    "tray": ([0.4, 0.3, 0.03], ["tray"]),
    "pitcher": ([0.14, 0.14, 0.22], ["pitcher", "carafe"]),
    "toaster": ([0.28, 0.18, 0.2], ["Toaster", "toaster"]),
    "coffee_maker": ([0.22, 0.28, 0.34], ["CoffeeMachine", "coffee_maker"]),
    "blender": ([0.18, 0.18, 0.38], ["blender"]),
    "microwave": ([0.48, 0.36, 0.28], ["Microwave", "microwave"]),
    "mixer": ([0.2, 0.3, 0.3], ["electric_mixer", "food_processor"]),
    "colander": ([0.26, 0.26, 0.11], ["colander"]),
    "tongs": ([0.05, 0.3, 0.04], ["tongs"]),
    "aluminum_foil": ([0.32, 0.06, 0.06], ["aluminum_foil", "AluminumFoil"]),
    "paper_towel": ([0.12, 0.12, 0.26], ["paper_towel", "PaperTowelRoll"]),
    "dish_towel": ([0.25, 0.2, 0.02], ["dishtowel", "napkin", "dinner_napkin"]),
    "sponge": ([0.1, 0.07, 0.04], ["sponge", "DishSponge"]),
    "dish_soap": ([0.07, 0.05, 0.2], ["liquid_soap__bottle", "bottle__of__liquid_soap"]),
    "salt_shaker": ([0.05, 0.05, 0.1], ["salt__shaker", "SaltShaker"]),
    "pepper_shaker": ([0.05, 0.05, 0.1], ["pepper__shaker", "PepperShaker"]),
    "spice_jar": ([0.05, 0.05, 0.1], ["cinnamon__shaker", "marjoram__shaker", "rosemary__shaker"]),
    "olive_oil": ([0.07, 0.07, 0.28], ["olive_oil__bottle", "cooking_oil__bottle", "bottle__of__cooking_oil"]),
    "vinegar": ([0.07, 0.07, 0.25], ["vinegar__bottle", "vanilla__bottle", "soy_sauce__bottle", "lemon_juice__bottle"]),
    # food
    "apple": ([0.08, 0.08, 0.08], ["apple", "Apple"]),
    "pear": ([0.07, 0.07, 0.1], ["pear"]),
    "orange": ([0.08, 0.08, 0.08], ["orange"]),
    "banana": ([0.2, 0.05, 0.04], ["banana"]),
    "lemon": ([0.07, 0.07, 0.07], ["lemon"]),
    "tomato": ([0.08, 0.08, 0.07], ["beefsteak_tomato", "Tomato", "tomato"]),
    "potato": ([0.1, 0.07, 0.06], ["potato", "Potato"]),
    "onion": ([0.08, 0.08, 0.08], ["vidalia_onion", "onion", "green_onion"]),
    "carrot": ([0.2, 0.04, 0.04], ["carrot"]),
    "bell_pepper": ([0.09, 0.09, 0.1], ["bell_pepper", "chili"]),
    "lettuce": ([0.16, 0.16, 0.14], ["Lettuce", "lettuce", "spinach", "broccoli"]),
    "garlic": ([0.05, 0.05, 0.05], ["clove", "garlic"]),
    "bread": ([0.28, 0.12, 0.1], ["Bread", "bread_slice", "bap", "loaf_of_bread"]),
    "egg": ([0.045, 0.045, 0.06], ["Egg", "egg"]),
    "carton_of_eggs": ([0.3, 0.11, 0.07], ["carton__of__eggs"]),
    "milk": ([0.09, 0.09, 0.25], ["milk__carton", "carton__of__milk"]),
    "juice": ([0.09, 0.09, 0.25], ["carton__of__orange_juice", "bottle__of__apple_juice", "chicken_broth__carton"]),
    "yogurt": ([0.08, 0.08, 0.09], ["cup__of__yogurt", "yogurt__carton"]),
    "butter": ([0.12, 0.07, 0.05], ["butter", "butter__package"]),
    "cheese": ([0.12, 0.08, 0.05], ["cheddar", "cheese"]),
    "meat": ([0.2, 0.14, 0.05], ["pack__of__ground_beef", "steak", "chicken", "bratwurst", "hotdog", "porkchop",
                                 "chicken_breast", "salmon", "prawn", "mussel"]),
    "canned_food": ([0.08, 0.08, 0.11], ["canned_food"]),
    "cereal_box": ([0.2, 0.07, 0.28], ["box__of__cereal"]),
    "pasta": ([0.2, 0.08, 0.05], ["pack__of__pasta"]),
    "flour_bag": ([0.16, 0.1, 0.25], ["flour__sack", "sugar__sack", "granulated_sugar__sack"]),
    "soda_can": ([0.066, 0.066, 0.12], ["can__of__soda"]),
    "wine_bottle": ([0.08, 0.08, 0.3], ["wine_bottle", "WineBottle", "bottle__of__wine", "bottle__of__champagne"]),
    "beer_bottle": ([0.065, 0.065, 0.24], ["beer_bottle", "bottle__of__beer"]),
    "water_bottle": ([0.07, 0.07, 0.24], ["water_bottle", "Bottle", "bottle"]),
    "salad": ([0.2, 0.2, 0.1], ["salad"]),
    "chocolate_box": ([0.2, 0.15, 0.05], ["box__of__chocolates", "chocolate_bar", "pack__of__chocolate_bar"]),
    # cleaning / laundry
    "detergent": ([0.15, 0.1, 0.28], ["detergent__bottle"]),
    "spray_bottle": ([0.1, 0.07, 0.26], ["SprayBottle", "disinfectant__bottle", "bleaching_agent__atomizer",
                                          "rubbing_alcohol__atomizer", "polish__bottle"]),
    "rag": ([0.3, 0.3, 0.02], ["rag", "Cloth"]),
    "scrub_brush": ([0.18, 0.07, 0.06], ["scrub_brush"]),
    "bucket": ([0.3, 0.3, 0.3], ["bucket"]),
    "laundry_basket": ([0.5, 0.35, 0.3], ["wicker_basket", "hamper", "LaundryHamper"]),
    "iron": ([0.28, 0.14, 0.15], ["iron"]),
    "trash_bag": ([0.3, 0.3, 0.35], ["GarbageBag", "plastic_bag"]),
    # bathroom
    "towel": ([0.4, 0.3, 0.06], ["Towel", "bath_towel", "towel"]),
    "hand_towel": ([0.3, 0.2, 0.04], ["hand_towel", "HandTowel"]),
    "soap_bar": ([0.09, 0.06, 0.03], ["bar_soap", "SoapBar"]),
    "soap_bottle": ([0.07, 0.07, 0.18], ["SoapBottle", "soap_dispenser"]),
    "shampoo": ([0.07, 0.05, 0.22], ["bottle__of__shampoo", "shampoo"]),
    "toothbrush": ([0.02, 0.19, 0.02], ["toothbrush"]),
    "toothpaste": ([0.18, 0.04, 0.04], ["toothpaste", "tube__of__toothpaste"]),
    "toilet_paper": ([0.11, 0.11, 0.1], ["ToiletPaper", "toilet_tissue", "toilet_paper"]),
    "tissue_box": ([0.23, 0.12, 0.1], ["TissueBox", "tissue", "box__of__tissue"]),
    "hair_dryer": ([0.25, 0.1, 0.22], ["hair_dryer"]),
    "razor": ([0.04, 0.15, 0.03], ["razor"]),
    "perfume": ([0.06, 0.04, 0.12], ["bottle__of__perfume", "lipstick"]),
    "pill_bottle": ([0.05, 0.05, 0.09], ["pill_bottle"]),
    # clothing and bedroom
    "sweater": ([0.35, 0.3, 0.06], ["sweater", "jersey", "blouse", "shirt", "tank_top", "dress", "garment"]),
    "trousers": ([0.35, 0.3, 0.05], ["trouser", "long_trousers", "short_pants", "skirt"]),
    "socks": ([0.12, 0.1, 0.04], ["sock", "undergarment", "brassiere"]),
    "coat": ([0.45, 0.35, 0.08], ["coat"]),
    "shoes": ([0.3, 0.22, 0.12], ["gym_shoe", "sandal", "boot", "Boots"]),
    "hat": ([0.3, 0.3, 0.12], ["hat"]),
    "belt": ([0.2, 0.15, 0.04], ["belt"]),
    "blanket": ([0.45, 0.35, 0.1], ["blanket", "sheet", "quilt"]),
    "pillow": ([0.5, 0.35, 0.14], ["pillow", "Pillow"]),
    "backpack": ([0.32, 0.2, 0.42], ["backpack", "carryall", "bag", "shoulder_bag"]),
    "handbag": ([0.3, 0.14, 0.22], ["handbag", "briefcase"]),
    "alarm_clock": ([0.12, 0.07, 0.1], ["AlarmClock", "alarm_clock"]),
    "watch": ([0.05, 0.04, 0.02], ["Watch", "watch"]),
    "jewelry_box": ([0.18, 0.12, 0.08], ["jewelry_box", "bobby_pin"]),
    # office / media
    "book": ([0.16, 0.23, 0.04], ["book", "Book", "hardback", "paperback_book", "textbook", "comic_book", "notebook"]),
    "magazine": ([0.21, 0.28, 0.01], ["magazine", "Newspaper", "newspaper", "mail", "letter"]),
    "folder": ([0.24, 0.31, 0.02], ["folder", "legal_document", "document", "paper"]),
    "pen": ([0.015, 0.14, 0.015], ["pen", "Pen", "marker"]),
    "pencil": ([0.01, 0.18, 0.01], ["pencil", "Pencil", "crayon"]),
    "pencil_case": ([0.2, 0.07, 0.05], ["pencil_box", "pencil_holder"]),
    "laptop": ([0.34, 0.24, 0.025], ["laptop", "Laptop"]),
    "keyboard": ([0.44, 0.14, 0.03], ["keyboard"]),
    "computer_mouse": ([0.06, 0.11, 0.04], ["mouse"]),
    "monitor": ([0.55, 0.2, 0.42], ["monitor", "Desktop"]),
    "cell_phone": ([0.075, 0.15, 0.01], ["CellPhone", "cellular_telephone"]),
    "remote_control": ([0.05, 0.18, 0.025], ["RemoteControl", "remote_control"]),
    "calculator": ([0.08, 0.15, 0.02], ["calculator"]),
    "stapler": ([0.04, 0.15, 0.05], ["stapler"]),
    "scissors": ([0.08, 0.2, 0.015], ["shears", "scissors"]),
    "tape": ([0.1, 0.1, 0.05], ["gummed_label", "tape"]),
    "cd": ([0.14, 0.125, 0.01], ["CD", "videodisk"]),
    "battery": ([0.05, 0.05, 0.02], ["battery"]),
    "credit_card": ([0.085, 0.054, 0.003], ["CreditCard", "credit_card", "money"]),
    "wallet": ([0.11, 0.09, 0.02], ["wallet"]),
    "keys": ([0.08, 0.04, 0.02], ["KeyChain", "key"]),
    "headphones": ([0.18, 0.16, 0.08], ["headset", "earphone"]),
    # decoration and leisure
    "vase": ([0.14, 0.14, 0.3], ["vase", "Vase"]),
    "candle": ([0.08, 0.08, 0.12], ["candle", "Candle", "dip_candle", "candle_holder", "candlestick"]),
    "picture_frame": ([0.2, 0.05, 0.25], ["picture_frame"]),
    "statue": ([0.12, 0.12, 0.28], ["statue", "Statue", "bust", "TableTopDecor"]),
    "houseplant": ([0.2, 0.2, 0.3], ["HousePlant", "flower", "rose"]),
    "table_lamp": ([0.25, 0.25, 0.45], ["table_lamp", "DeskLamp"]),
    "board_game": ([0.4, 0.3, 0.06], ["board_game", "jigsaw_puzzle", "jigsaw"]),
    "toy": ([0.15, 0.1, 0.12], ["toy_figure", "doll", "toy_dice", "die", "train_set", "alphabet_abacus"]),
    "teddy_bear": ([0.25, 0.2, 0.3], ["TeddyBear", "teddy"]),
    "basketball": ([0.24, 0.24, 0.24], ["BasketBall", "basketball"]),
    "baseball_bat": ([0.07, 0.85, 0.07], ["BaseballBat", "baseball_bat"]),
    "tennis_racket": ([0.28, 0.68, 0.04], ["TennisRacket", "tennis_racket"]),
    "dumbbell": ([0.3, 0.1, 0.1], ["Dumbbell", "dumbbell"]),
    "gift_box": ([0.25, 0.25, 0.15], ["gift_box", "package", "packing_box", "Box", "storage_box", "carton"]),
    # tools
    "toolbox": ([0.45, 0.22, 0.2], ["toolbox"]),
    "drill": ([0.2, 0.08, 0.22], ["drill"]),
    "hammer": ([0.3, 0.12, 0.03], ["hammer"]),
    "screwdriver": ([0.03, 0.22, 0.03], ["screwdriver"]),
    "flashlight": ([0.05, 0.2, 0.05], ["flashlight"]),
    "light_bulb": ([0.06, 0.06, 0.11], ["light_bulb"]),
    "watering_can": ([0.4, 0.15, 0.25], ["watering_can"]),
    "glove": ([0.12, 0.24, 0.03], ["glove", "batting_glove", "baseball_glove"]),
}

#: (source receptacle name, room type or "*") -> our receptacle. Sources' cabinets
#: are resolved by room, because the same generic "bottom cabinet" is a dresser in a
#: bedroom and a vanity in a bathroom.
RECEPTACLE_ALIASES: dict[str, dict[str, str]] = {
    "bottom_cabinet": {"kitchen": "cabinet", "bedroom": "dresser", "childs_room": "dresser",
                       "bathroom": "bathroom_cabinet", "living_room": "sideboard", "dining_room": "sideboard",
                       "television_room": "tv_stand", "private_office": "filing_cabinet", "garage": "tool_chest",
                       "entryway": "shoe_cabinet", "corridor": "shoe_cabinet", "closet": "wardrobe",
                       "*": "cabinet"},
    "cabinet": {"bathroom": "bathroom_cabinet", "bedroom": "dresser", "garage": "tool_chest",
                "storage_room": "storage_cabinet", "*": "cabinet"},
    "top_cabinet": {"*": "cabinet"},
    "bottom_cabinet_no_top": {"kitchen": "kitchen_drawers", "*": "cabinet"},
    "fridge": {"*": "fridge"}, "electric_refrigerator": {"*": "fridge"}, "Fridge": {"*": "fridge"},
    "dishwasher": {"*": "dishwasher"}, "oven": {"*": "oven"}, "washer": {"*": "washer"},
    "clothes_dryer": {"*": "clothes_dryer"}, "wardrobe": {"*": "wardrobe"},
    "cedar_chest": {"*": "chest"}, "nightstand": {"*": "nightstand"},
    "Dresser": {"*": "dresser"}, "dresser": {"*": "dresser"}, "TVStand": {"*": "tv_stand"},
    "standing_tv": {"*": "tv_stand"},
    "countertop": {"*": "countertop"}, "CounterTop": {"*": "countertop"},
    "furniture_sink": {"bathroom": "bathroom_cabinet", "*": "sink"}, "sink": {"*": "sink"}, "Sink": {"*": "sink"},
    "multi_station_furniture_sink": {"*": "sink"}, "pedestal_sink": {"*": "sink"}, "drop_in_sink": {"*": "sink"},
    "stove": {"*": "stove"}, "burner": {"*": "stove"},
    "table": {"kitchen": "breakfast_table", "*": "dining_table"}, "DiningTable": {"*": "dining_table"},
    "breakfast_table": {"dining_room": "dining_table", "kitchen": "breakfast_table", "private_office": "desk",
                        "childs_room": "desk", "*": "breakfast_table"},
    "coffee_table": {"*": "coffee_table"}, "CoffeeTable": {"*": "coffee_table"},
    "SideTable": {"*": "side_table"}, "console_table": {"*": "console_table"},
    "desk": {"*": "desk"}, "Desk": {"*": "desk"},
    "bed": {"*": "bed"}, "Bed": {"*": "bed"}, "sofa": {"*": "sofa"}, "Sofa": {"*": "sofa"},
    "armchair": {"*": "armchair"}, "ArmChair": {"*": "armchair"}, "ottoman": {"*": "ottoman"},
    "Ottoman": {"*": "ottoman"},
    "bookcase": {"*": "bookcase"}, "shelf": {"*": "shelving_unit"}, "ShelvingUnit": {"*": "shelving_unit"},
    "toilet": {"*": "toilet"}, "Toilet": {"*": "toilet"}, "bathtub": {"*": "bathtub"},
    "piano": {"*": "piano"},
    "straight_chair": {"*": "chair"}, "swivel_chair": {"*": "chair"}, "chair": {"*": "chair"},
    "Chair": {"*": "chair"},
    "floor_lamp": {"*": "floor_lamp"}, "FloorLamp": {"*": "floor_lamp"}, "pot_plant": {"*": "pot_plant"},
    "shower_stall": {"*": "shower_stall"}, "treadmill": {"*": "treadmill"}, "car": {"*": "car"},
    "crib": {"*": "crib"}, "public_trash_can": {"*": "trash_can"}, "trash_can": {"*": "trash_can"},
    "GarbageCan": {"*": "trash_can"},
}

#: AI2-THOR room annotation names -> our room types.
PROCTHOR_ROOMS = {"inKitchens": "kitchen", "inLivingRooms": "living_room", "inBedrooms": "bedroom",
                  "inBathrooms": "bathroom"}
#: Reading of the 0/1/2 flags in placement-annotations.json as occurrence probabilities.
PROCTHOR_FLAG_P = {0: 0.0, 1: 0.3, 2: 0.7}
#: Pseudo-room count the ProcTHOR flag is worth when blended with iGibson room counts.
PROCTHOR_WEIGHT = 4.0

#: Hand-set pseudo-counts for receptacle/relation pairs that the sources barely cover
#: (closed drawers and cabinets outside kitchens). Labelled "hand" in PROVENANCE.md.
HAND_COUNTS: dict[tuple[str, str], dict[str, float]] = {
    ("dresser", "inside"): {"sweater": 4, "trousers": 3, "socks": 4, "belt": 1, "jewelry_box": 1, "watch": 1},
    ("nightstand", "inside"): {"book": 2, "magazine": 1, "pill_bottle": 1, "cell_phone": 1, "watch": 1,
                               "battery": 1, "pen": 1, "headphones": 1},
    ("nightstand", "on"): {"alarm_clock": 3, "table_lamp": 3, "book": 2, "cell_phone": 1, "water_glass": 1},
    ("wardrobe", "inside"): {"coat": 2, "sweater": 2, "shoes": 2, "hat": 1, "handbag": 1, "blanket": 1, "backpack": 1},
    ("kitchen_drawers", "inside"): {"fork": 3, "spoon": 3, "knife": 3, "spatula": 2, "ladle": 1, "tongs": 1,
                                    "dish_towel": 2, "aluminum_foil": 1, "scissors": 1},
    ("filing_cabinet", "inside"): {"folder": 4, "magazine": 1, "stapler": 1, "pen": 1, "calculator": 1, "tape": 1},
    ("tool_chest", "inside"): {"drill": 2, "hammer": 2, "screwdriver": 2, "flashlight": 1, "light_bulb": 1,
                               "battery": 1, "glove": 1, "tape": 1},
    ("tool_chest", "on"): {"toolbox": 1, "flashlight": 1, "glove": 1, "spray_bottle": 1},
    ("workbench", "on"): {"toolbox": 2, "drill": 2, "hammer": 1, "screwdriver": 1, "glove": 1, "bucket": 1,
                          "watering_can": 1},
    ("bathroom_cabinet", "inside"): {"towel": 2, "toilet_paper": 3, "shampoo": 2, "soap_bar": 1, "toothpaste": 1,
                                     "hair_dryer": 1, "razor": 1, "pill_bottle": 1, "spray_bottle": 1},
    ("bathroom_cabinet", "on"): {"soap_bottle": 2, "toothbrush": 2, "toothpaste": 1, "hand_towel": 1, "perfume": 1},
    ("sideboard", "inside"): {"plate": 2, "wine_glass": 2, "bowl": 1, "candle": 1, "dish_towel": 1, "wine_bottle": 1},
    ("tv_stand", "inside"): {"cd": 2, "board_game": 2, "remote_control": 1, "book": 1, "battery": 1},
    ("tv_stand", "on"): {"remote_control": 2, "vase": 1, "picture_frame": 1, "statue": 1},
    ("shoe_cabinet", "inside"): {"shoes": 4, "hat": 1, "glove": 1},
    ("shoe_cabinet", "on"): {"keys": 2, "wallet": 1, "magazine": 1, "vase": 1},
    ("storage_cabinet", "inside"): {"toilet_paper": 1, "paper_towel": 1, "detergent": 1, "spray_bottle": 1,
                                    "light_bulb": 1, "battery": 1, "gift_box": 1, "bucket": 1, "canned_food": 1},
    ("chest", "inside"): {"blanket": 3, "pillow": 1, "toy": 2, "board_game": 1, "gift_box": 1},
    ("clothes_dryer", "inside"): {"towel": 2, "sweater": 2, "socks": 2, "trousers": 1},
    ("bookcase", "on"): {"book": 6, "picture_frame": 1, "vase": 1, "statue": 1, "candle": 1},
    ("shelving_unit", "on"): {"book": 2, "houseplant": 1, "gift_box": 1, "vase": 1, "candle": 1},
    ("piano", "on"): {"book": 2, "vase": 1, "picture_frame": 1, "candle": 1},
    ("console_table", "on"): {"keys": 2, "vase": 1, "picture_frame": 1, "magazine": 1, "table_lamp": 1},
    ("dishwasher", "inside"): {"plate": 2, "bowl": 2, "mug": 1, "cup": 1, "fork": 1, "wine_glass": 1},
    ("oven", "inside"): {"baking_sheet": 2, "pot": 1, "frying_pan": 1},
    ("washer", "inside"): {"towel": 1, "sweater": 1, "socks": 1},
}
#: Hand-set floor values of P(room type has receptacle) where the house scenes leave
#: a room type (nearly) unfurnished: iGibson storage rooms and closets are mostly empty
#: shells, while real ones hold shelves and cupboards. Labelled "hand" in PROVENANCE.md.
HAND_ROOM_FLOOR: dict[str, dict[str, float]] = {
    "storage_room": {"shelving_unit": 0.7, "storage_cabinet": 0.5},
    "closet": {"wardrobe": 0.7, "shelving_unit": 0.4, "dresser": 0.2},
    "garage": {"workbench": 0.6, "shelving_unit": 0.5, "tool_chest": 0.5},
    "pantry_room": {"shelving_unit": 0.8, "storage_cabinet": 0.4},
    "corridor": {"console_table": 0.3, "shoe_cabinet": 0.25},
    "entryway": {"console_table": 0.4, "shoe_cabinet": 0.7},
    "staircase": {"console_table": 0.3, "pot_plant": 0.3},
    "exercise_room": {"shelving_unit": 0.4, "storage_cabinet": 0.3},
    "television_room": {"armchair": 0.4, "coffee_table": 0.6},
    "bedroom": {"nightstand": 0.6, "wardrobe": 0.4},
    "childs_room": {"nightstand": 0.3, "chest": 0.3},
    "private_office": {"shelving_unit": 0.3},
}
#: Weight of the room-consistency factor used when sampling objects:
#: P(o | receptacle, room) ~ P(o | receptacle) * (EPS + P(o | room)).
ROOM_OBJECT_EPS = 0.05


# --------------------------------------------------------------------------------------
# Counting
# --------------------------------------------------------------------------------------

def _alias_index() -> dict[str, str]:
    idx: dict[str, str] = {}
    for name, (_, aliases) in OBJECTS.items():
        for a in aliases + [name]:
            idx.setdefault(a, name)
    return idx


def _room_type(label: str) -> str:
    return re.sub(r"_\d+$", "", label)


def _rec(source: str, room: str) -> str | None:
    table = RECEPTACLE_ALIASES.get(source)
    if table is None:
        return None
    return table.get(room, table.get("*"))


def _stem(token: str) -> str:
    """bddl instance token ``salt__shaker.n.01_2`` -> synset stem ``salt__shaker``."""
    return re.sub(r"_\d+$", "", token.lstrip("?")).split(".")[0]


def count_houses(bddl_dir: Path, objidx: dict[str, str]):
    """Room -> receptacle presence and room -> object counts from the house scenes."""
    scenes = json.loads((bddl_dir / "generated_data" / "combined_room_object_list.json").read_text())["scenes"]
    n_rooms = collections.Counter()
    has = collections.defaultdict(collections.Counter)
    counts = collections.defaultdict(collections.Counter)
    room_obj = collections.defaultdict(collections.Counter)
    for scene, rooms in scenes.items():
        if not (scene.endswith("_int") or scene.startswith("house_")):
            continue
        for label, inv in rooms.items():
            rt = _room_type(label)
            if rt not in ROOM_TYPES:
                continue
            n_rooms[rt] += 1
            seen = collections.Counter()
            for model, n in inv.items():
                cat = model.split("-")[0]
                rec = _rec(cat, rt)
                if rec is not None:
                    seen[rec] += n
                elif cat in objidx:
                    room_obj[rt][objidx[cat]] += n
            for rec, n in seen.items():
                has[rt][rec] += 1
                counts[rt][rec] += n
    return n_rooms, has, counts, room_obj


def count_activities(bddl_dir: Path, objidx: dict[str, str]):
    """(receptacle, relation) -> object counts and room -> object/receptacle counts."""
    rel = collections.defaultdict(collections.Counter)
    room_obj = collections.defaultdict(collections.Counter)
    room_rec = collections.defaultdict(collections.Counter)
    files = sorted(glob.glob(str(bddl_dir / "activity_definitions" / "*" / "problem*.bddl")))
    for f in files:
        text = Path(f).read_text()
        where = {tok: room for tok, room in re.findall(r"\(inroom\s+(\S+)\s+(\S+)\)", text)}
        for tok, room in where.items():
            rec = _rec(_stem(tok), room)
            if rec is not None and room in ROOM_TYPES:
                room_rec[room][rec] += 1
        for relation, obj, base in re.findall(r"\((inside|ontop)\s+(\S+)\s+(\S+)\)", text):
            base_tok = base.lstrip("?")
            room = where.get(base_tok)
            if room is None:
                continue
            rec = _rec(_stem(base_tok), room)
            o = objidx.get(_stem(obj))
            if rec is None or o is None:
                continue
            rel[(rec, "inside" if relation == "inside" else "on")][o] += 1
            if room in ROOM_TYPES:
                room_obj[room][o] += 1
    return len(files), rel, room_obj, room_rec


def count_procthor(db: Path, objidx: dict[str, str]):
    rec_json = json.loads((db / "receptacles.json").read_text())
    ann = json.loads((db / "placement-annotations.json").read_text())
    rel = collections.defaultdict(collections.Counter)
    for rname, objs in rec_json.items():
        rec = _rec(rname, "*")
        if rec is None:
            continue
        relation = "inside" if RECEPTACLES[rec]["interior"] and rec == "fridge" else "on"
        for oname, v in objs.items():
            o = objidx.get(oname)
            if o is not None:
                rel[(rec, relation)][o] += v["count"]
    room_flags = collections.defaultdict(dict)
    room_obj = collections.defaultdict(collections.Counter)
    for key, rt in PROCTHOR_ROOMS.items():
        for name, flag in ann[key].items():
            if flag is None:
                continue
            rec = _rec(name, rt)
            if rec is not None and ann["onFloor"].get(name):
                room_flags[rt][rec] = max(room_flags[rt].get(rec, 0), flag)
            o = objidx.get(name)
            if o is not None and flag:
                room_obj[rt][o] += flag
    return rel, room_flags, room_obj


# --------------------------------------------------------------------------------------
# Assembly
# --------------------------------------------------------------------------------------

def _normalise(c: dict[str, float]) -> dict[str, float]:
    tot = float(sum(c.values()))
    return {k: round(v / tot, 5) for k, v in sorted(c.items(), key=lambda kv: (-kv[1], kv[0])) if v > 0} if tot else {}


def derive(bddl_dir: Path, procthor_dir: Path | None) -> dict:
    objidx = _alias_index()
    n_rooms, has, counts, house_room_obj = count_houses(bddl_dir, objidx)
    n_act, act_rel, act_room_obj, act_room_rec = count_activities(bddl_dir, objidx)
    if procthor_dir is not None:
        pt_rel, pt_flags, pt_room_obj = count_procthor(procthor_dir, objidx)
    else:
        pt_rel, pt_flags, pt_room_obj = {}, {}, {}

    room_receptacle: dict[str, dict] = {}
    for rt in ROOM_TYPES:
        n = n_rooms[rt]
        flags = pt_flags.get(rt, {})
        w = PROCTHOR_WEIGHT if flags else 0.0
        act = act_room_rec.get(rt, collections.Counter())
        act_tot = sum(act.values())
        entry = {}
        for rec in RECEPTACLES:
            num = float(has[rt][rec]) + w * PROCTHOR_FLAG_P.get(flags.get(rec, 0), 0.0)
            den = n + w
            p = num / den if den else 0.0
            # BEHAVIOR activities only say a receptacle occurs in a room type; they lift
            # p for room types the house scenes barely sample (weight: one pseudo-room).
            if act_tot and act[rec]:
                p = (p * den + min(1.0, 3.0 * act[rec] / act_tot)) / (den + 1.0)
            hand_p = HAND_ROOM_FLOOR.get(rt, {}).get(rec, 0.0)
            p = max(p, hand_p)
            if p <= 0.0:
                continue
            mean = counts[rt][rec] / has[rt][rec] if has[rt][rec] else 1.0
            entry[rec] = {"p": round(min(p, 1.0), 4), "mean_count": round(max(1.0, mean), 2)}
        room_receptacle[rt] = dict(sorted(entry.items(), key=lambda kv: -kv[1]["p"]))

    receptacle_object: dict[str, dict] = {}
    sources: dict[str, dict] = {}
    for rec, spec in RECEPTACLES.items():
        kind = spec.get("kind", "receptacle")
        if kind != "receptacle":
            continue
        out = {}
        src = {}
        for relation in ("on", "inside"):
            if relation == "inside" and not spec["interior"]:
                continue
            c = collections.Counter()
            c.update(act_rel.get((rec, relation), {}))
            b = sum(c.values())
            c.update(pt_rel.get((rec, relation), {}))
            t = sum(c.values()) - b
            hand = HAND_COUNTS.get((rec, relation), {})
            # bookcase "inside" in BEHAVIOR means on its open shelves
            if rec in ("bookcase", "shelving_unit") and relation == "on":
                c.update(act_rel.get((rec, "inside"), {}))
            for k, v in hand.items():
                c[k] += v
            if c:
                out[relation] = _normalise(c)
                src[relation] = {"bddl_activities": b, "procthor": t, "hand": sum(hand.values())}
        if out:
            receptacle_object[rec] = out
            sources[rec] = src

    room_object: dict[str, dict] = {}
    for rt in ROOM_TYPES:
        c = collections.Counter()
        c.update(act_room_obj.get(rt, {}))
        c.update(house_room_obj.get(rt, {}))
        c.update(pt_room_obj.get(rt, {}))
        if c:
            room_object[rt] = _normalise(c)

    receptacles = {}
    for rec, spec in RECEPTACLES.items():
        receptacles[rec] = {
            "kind": spec.get("kind", "receptacle"),
            "articulation": spec["art"],
            "parts": spec["parts"],
            "interior": spec["interior"],
            "size": spec["size"],
            "against_wall": spec.get("wall", True),
            "on_rate": spec.get("on", 0.0),
            "inside_rate": spec.get("inside", 0.0),
        }
    return {
        "about": "Room -> receptacle -> object priors for momallm-pipeline; derived by "
                 "scripts/derive_priors.py; sources and licences in PROVENANCE.md.",
        "room_object_eps": ROOM_OBJECT_EPS,
        "room_types": {k: v for k, v in ROOM_TYPES.items()},
        "receptacles": receptacles,
        "objects": {k: {"size": v[0]} for k, v in OBJECTS.items()},
        "room_receptacle": room_receptacle,
        "receptacle_object": receptacle_object,
        "room_object": room_object,
        "evidence": {
            "house_rooms_per_type": dict(sorted(n_rooms.items())),
            "bddl_activity_files": n_act,
            "procthor_used": procthor_dir is not None,
            "receptacle_object_counts": sources,
        },
    }


def main(argv: list[str] | None = None) -> int:
    import bddl

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bddl", type=Path, default=Path(os.path.dirname(bddl.__file__)))
    ap.add_argument("--procthor", type=Path, default=None, help="procthor/databases directory")
    ap.add_argument("--out", type=Path,
                    default=Path(__file__).resolve().parents[1] / "plugins" / "simulator" / "data" / "priors.json")
    args = ap.parse_args(argv)
    if args.procthor is None:
        print("warning: --procthor not given; AI2-THOR counts are left out", file=sys.stderr)
    priors = derive(args.bddl, args.procthor)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(priors, indent=1, sort_keys=False) + "\n")
    print(f"wrote {args.out}: {len(priors['room_types'])} room types, {len(priors['receptacles'])} receptacle "
          f"types ({sum(1 for r in priors['receptacles'].values() if r['kind'] == 'receptacle')} hold objects), "
          f"{len(priors['objects'])} object categories")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
