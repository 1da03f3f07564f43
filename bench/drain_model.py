#!/usr/bin/env python3
"""A model of how a CUDA call's blocks fill the SMs (bench/RESULTS.md): the warps' costs of
`rotorsweep_warp_schedule LANES REVS N --warp-costs` (the reference case, batched warps) as
block lifetimes, dispatched onto the resident-block slots the way the hardware does it, a
free slot taking the next block of the highest-priority launch that has one. Each warp is
taken to run at a fixed rate whatever shares its SM (the float kernel is latency-bound: issue
slots ~70 % busy at full occupancy), so a block lives as long as its slowest warp's
instructions, a launch's revolutions back to back (a thread goes on with its next
revolution; the warp waits only at the launch's end). It prints the lane-step rate of each
way of launching a call against one launch without any drain (every slot busy until the work
runs out) and against one launch as it drains (main). Shorter launches fill the drain with
other pieces' blocks but make warps wait for their slowest thread more often.

  rotorsweep_warp_schedule 1024 10 4096 --warp-costs > costs.csv
  bench/drain_model.py costs.csv [--sms 132] [--blocks-per-sm 6]
"""
import argparse
import csv
import heapq
from collections import defaultdict


def block_costs(costs, spans):
    """Per block type (4 consecutive warps of the 1024-lane pattern), its lifetime in each
    launch of the call: the slowest warp's instructions over the launch's revolutions, back
    to back."""
    warps = sorted({w for w, _, _ in costs})
    types = len(warps) // 4
    out = []
    for b in range(types):
        out.append([max(costs[(w, r0, r1 - r0)] for w in warps[4 * b:4 * b + 4]) for r0, r1 in spans])
    return out


def simulate(launches, slots):
    """launches: list of dicts with 'blocks' (list of lifetimes), 'prio' (lower first),
    'after' (index of the launch it waits for, or None). Returns the makespan."""
    n = len(launches)
    left = [len(l['blocks']) for l in launches]  # blocks not yet finished
    nxt = [0] * n  # next block to dispatch
    waiting = defaultdict(list)
    ready = []  # (prio, order, launch)
    order = 0
    for i, l in enumerate(launches):
        if l['after'] is None:
            heapq.heappush(ready, (l['prio'], order, i))
            order += 1
        else:
            waiting[l['after']].append(i)
    free = slots
    running = []  # (end time, launch)
    t = 0.0
    while ready or running:
        while free > 0 and ready:
            i = ready[0][2]
            d = launches[i]['blocks'][nxt[i]]
            nxt[i] += 1
            heapq.heappush(running, (t + d, i))
            free -= 1
            if nxt[i] == len(launches[i]['blocks']):
                heapq.heappop(ready)
        t, i = heapq.heappop(running)  # the times only grow: the last one is the makespan
        free += 1
        left[i] -= 1
        if left[i] == 0:
            for j in waiting.pop(i, []):
                heapq.heappush(ready, (launches[j]['prio'], order, j))
                order += 1
    return t


def call(costs, lanes, revs, pieces, rev_chunk, own_streams, priorities):
    """The launches of one call of `lanes` lanes: `pieces` pieces, each on its own
    prioritized stream (own_streams) or taking turns on two streams, its revolutions in
    launches of rev_chunk (0: all at once)."""
    chunk = rev_chunk or revs
    spans = [(r0, min(revs, r0 + chunk)) for r0 in range(0, revs, chunk)]
    bc = block_costs(costs, spans)
    types = len(bc)
    blocks = lanes // 128
    per_piece = -(-blocks // pieces)
    launches = []
    last_on_stream = {}
    for p in range(pieces):
        b0, b1 = p * per_piece, min(blocks, (p + 1) * per_piece)
        stream = p if own_streams else p % 2
        # The last three pieces share the lowest priority (cuda_backend.cu): alone at the end,
        # a piece's launches would each drain with nothing beside them.
        prio = min(p, priorities - 1, max(0, pieces - 3)) if own_streams else 0
        for k in range(len(spans)):
            launches.append({'blocks': [bc[b % types][k] for b in range(b0, b1)], 'prio': prio,
                             'after': last_on_stream.get(stream)})
            last_on_stream[stream] = len(launches) - 1
    return launches


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('costs')
    ap.add_argument('--sms', type=int, default=132)
    ap.add_argument('--blocks-per-sm', type=int, default=6)
    ap.add_argument('--priorities', type=int, default=6, help='stream priority levels (H100: 6)')
    ap.add_argument('--pieces', type=int, nargs='*', default=[], help='more piece counts, own streams, in launches of each length the costs hold')
    a = ap.parse_args()
    costs = {}
    for r in csv.DictReader(open(a.costs)):
        costs[(int(r['warp']), int(r['first_rev']), int(r['revs']))] = float(r['warp_instructions'])
    revs = max(n for _, _, n in costs)
    lengths = sorted({n for _, _, n in costs})
    slots = a.sms * a.blocks_per_sm
    print(f'{slots} block slots, {revs} revolutions a call, warp costs of {len({w for w, _, _ in costs})} warps, '
          f'launches of {lengths} revolutions\n')
    print('| lanes | launches | rate / main\'s without a drain | rate / main at 1M lanes |\n|---|---|---|---|')
    schemes = [('one launch (main)', 1, 0, False), ('8 pieces on two streams (pieces8)', 8, 0, False)]
    for pieces in [8, 4, 2] + a.pieces:
        for chunk in lengths:
            schemes.append((f'{pieces} pieces, own streams, {chunk} revolution{"s" if chunk > 1 else ""} a launch'
                            f' (s{pieces}r{chunk})', pieces, chunk, True))
    main_span = None  # one launch of 1M lanes
    for lanes in (1 << 20, 1 << 22):
        for name, pieces, chunk, own in schemes:
            if lanes > 1 << 20 and pieces > 1:
                continue
            launches = call(costs, lanes, revs, pieces, chunk, own, a.priorities)
            span = simulate(launches, slots)
            if pieces == 1:
                work = sum(sum(l['blocks']) for l in launches)  # a block's life over the call
                main_span = main_span or span
            # Rates a lane-step: 4M lanes are 4x the work of 1M.
            print(f'| {lanes} | {name} | {work / slots / span:.3f} | {main_span * lanes / (1 << 20) / span:.3f} |')


if __name__ == '__main__':
    main()
