// Where things stand in the 3-D view. An object with a pose (the knowledge base's `properties.pose`
// [x, y, theta] or [x, y, z], written by the world loader and the executor) stands there. Without
// one the view lays the household out schematically from the symbolic facts alone: rooms side by
// side, furniture in its room (`in-room`), transportables on their holder (`position`), stacked.
// Pure functions of the knowledge base's objects (GET /objects), world frame z up, metres.

export const ROOM_SIZE = 5.0;

export function layoutHousehold(objects) {
  const byName = new Map(objects.map((o) => [o.name, o]));
  const attr = (o, key) => (o && o.attributes ? o.attributes[key] : undefined);
  const rooms = [...new Set(objects.map((o) => attr(o, 'in-room')).filter(Boolean))].sort();
  const roomOrigin = new Map(rooms.map((room, i) => [room, [i * (ROOM_SIZE + 0.5), 0]]));
  const positions = new Map();
  const poseOf = (o) => {
    const pose = o && o.properties && o.properties.pose;
    if (!Array.isArray(pose) || pose.length < 2 || !pose.every(Number.isFinite)) return null;
    return [pose[0], pose[1], o.type !== 'robot' && pose.length >= 3 ? pose[2] : 0];
  };
  // furniture and persons: slots along the room's walls
  const slotsUsed = new Map();
  for (const o of [...objects].sort((a, b) => a.name.localeCompare(b.name))) {
    const room = attr(o, 'in-room');
    if (!room || o.type === 'robot') continue;
    const pose = poseOf(o);
    if (pose) { positions.set(o.name, pose); continue; }
    const k = slotsUsed.get(room) || 0;
    slotsUsed.set(room, k + 1);
    const [ox, oy] = roomOrigin.get(room);
    const angle = (k * 2 * Math.PI) / 6;
    positions.set(o.name, [ox + ROOM_SIZE / 2 + 1.6 * Math.cos(angle), oy + ROOM_SIZE / 2 + 1.6 * Math.sin(angle), 0]);
  }
  // the robot: its pose, else the middle of its room
  for (const o of objects.filter((x) => x.type === 'robot')) {
    const pose = poseOf(o);
    const room = attr(o, 'in-room');
    if (pose) positions.set(o.name, pose);
    else if (room && roomOrigin.has(room)) {
      const [ox, oy] = roomOrigin.get(room);
      positions.set(o.name, [ox + ROOM_SIZE / 2, oy + ROOM_SIZE / 2, 0]);
    }
  }
  // transportables: on their holder (resolved recursively: a rose in a vase on a table)
  const stackCount = new Map();
  const resolve = (name, depth) => {
    if (positions.has(name)) return positions.get(name);
    const o = byName.get(name);
    const holder = attr(o, 'position');
    if (!o || !holder || depth > 8) return null;
    const pose = poseOf(o);
    if (pose) { positions.set(name, pose); return pose; }
    const base = resolve(holder, depth + 1);
    if (!base) return null;
    const k = stackCount.get(holder) || 0;
    stackCount.set(holder, k + 1);
    const p = [base[0] + 0.18 * ((k % 4) - 1.5), base[1] + 0.18 * (Math.floor(k / 4) - 0.5), base[2] + 0.75];
    positions.set(name, p);
    return p;
  };
  for (const o of objects) if (attr(o, 'position')) resolve(o.name, 0);
  // With real poses (a world file seeded the knowledge base) the schematic rooms would not match:
  // the caller draws one floor under the posed objects instead.
  const posed = objects.some((o) => poseOf(o) !== null);
  return { rooms: posed ? [] : rooms.map((r) => ({ name: r, origin: roomOrigin.get(r), size: ROOM_SIZE })), positions, posed };
}
