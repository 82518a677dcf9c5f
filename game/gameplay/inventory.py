"""The player's inventory: weapons with magazines and reserve ammo, health packs, keycards."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class WeaponSpec:
    name: str
    damage: float
    fire_interval: float  # seconds between shots
    magazine: int
    reload_time: float
    bullet_speed: float
    spread: float  # radians, random per shot (seeded)
    automatic: bool  # fires while held
    infinite_reserve: bool = False


WEAPONS: dict[str, WeaponSpec] = {
    "pistol": WeaponSpec(
        "pistol",
        damage=25.0,
        fire_interval=0.28,
        magazine=12,
        reload_time=1.1,
        bullet_speed=45.0,
        spread=0.01,
        automatic=False,
        infinite_reserve=True,
    ),
    "rifle": WeaponSpec(
        "rifle",
        damage=18.0,
        fire_interval=0.1,
        magazine=30,
        reload_time=1.6,
        bullet_speed=60.0,
        spread=0.035,
        automatic=True,
    ),
}
HEALTH_PACK = 40.0
MAX_HEALTH = 100.0


@dataclass
class WeaponState:
    spec: WeaponSpec
    loaded: int
    reserve: int


@dataclass
class Inventory:
    weapons: dict[str, WeaponState] = field(default_factory=dict)
    order: list[str] = field(default_factory=list)
    current: str = ""
    keys: set[str] = field(default_factory=set)
    health_packs: int = 0

    @classmethod
    def starting(cls) -> Inventory:
        inv = cls()
        inv.add_weapon("pistol", reserve=0)
        return inv

    @property
    def weapon(self) -> WeaponState:
        return self.weapons[self.current]

    def add_weapon(self, name: str, reserve: int | None = None) -> bool:
        """Pick up a weapon: new ones are equipped; a known one gives its ammo."""
        spec = WEAPONS[name]
        if name in self.weapons:
            self.weapons[name].reserve += spec.magazine
            return False
        self.weapons[name] = WeaponState(spec, spec.magazine, spec.magazine * 2 if reserve is None else reserve)
        self.order.append(name)
        self.current = name
        return True

    def add_ammo(self, amount: int) -> str:
        """Ammo goes to the current weapon if it uses reserve ammo, else the first that does."""
        target = self.current
        if self.weapons[target].spec.infinite_reserve:
            finite = [n for n in self.order if not self.weapons[n].spec.infinite_reserve]
            target = finite[0] if finite else target
        self.weapons[target].reserve += amount
        return target

    def switch(self, step: int = 1) -> str:
        index = self.order.index(self.current)
        self.current = self.order[(index + step) % len(self.order)]
        return self.current

    def select(self, name: str) -> bool:
        if name in self.weapons:
            self.current = name
            return True
        return False

    def can_fire(self) -> bool:
        return self.weapon.loaded > 0

    def use_round(self) -> None:
        self.weapon.loaded -= 1

    def needs_reload(self) -> bool:
        w = self.weapon
        return w.loaded < w.spec.magazine and (w.reserve > 0 or w.spec.infinite_reserve)

    def reload(self) -> int:
        """Refill the magazine from reserve; returns rounds moved."""
        w = self.weapon
        want = w.spec.magazine - w.loaded
        moved = want if w.spec.infinite_reserve else min(want, w.reserve)
        w.loaded += moved
        if not w.spec.infinite_reserve:
            w.reserve -= moved
        return moved

    def to_dict(self) -> dict:
        return {
            "weapons": {n: [w.loaded, w.reserve] for n, w in self.weapons.items()},
            "order": list(self.order),
            "current": self.current,
            "keys": sorted(self.keys),
            "health_packs": self.health_packs,
        }

    @classmethod
    def from_dict(cls, data: dict) -> Inventory:
        inv = cls()
        for name in data.get("order", []):
            if name in WEAPONS:
                loaded, reserve = data["weapons"][name]
                inv.weapons[name] = WeaponState(WEAPONS[name], int(loaded), int(reserve))
                inv.order.append(name)
        if not inv.order:
            return cls.starting()
        inv.current = data["current"] if data.get("current") in inv.weapons else inv.order[0]
        inv.keys = set(data.get("keys", []))
        inv.health_packs = int(data.get("health_packs", 0))
        return inv
