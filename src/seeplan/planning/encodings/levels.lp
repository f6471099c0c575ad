% levels.lp -- a measured reach relation that measured raised neighbours: each part's level, and
% the reach checks of a neighbour at its level alone (loaded with checks.lp instead of its
% reach_blocker rule, when seeplan.world.geometry.CheckModel.levels).
%
% Input : reach_parts, near_at(S0,Cb,C) (Cb is C's neighbour on side S0, the side's name on the
%         table: checks.lp's near/3, which is then not given), on_side(S0,L,S) (side S0 at level
%         L is the side S that matters), side_level(S,L) (side S checks neighbours at level L),
%         next_level(L,R,L2) (a part on a part at level L lying R is at level L2:
%         seeplan.world.reach.next_level), always(Rb,Ro,S) (a raised part lying Rb on side S
%         may block a part lying Ro in the hand, whatever the shapes), with the external
%         blocks_raised(Rb,Ro,S) (the basis, seeplan.world.checks.Raised: true, the check fails;
%         assigned as the other check externals are, so NONE ignores it) or, settled, its fact;
%         is_at/3, ori_is/3, cell/1, object/1, moved/2, dest/2, tcell/3, pick_cell/2,
%         dest_cell/2, part/4 of checks.lp
% Output: level(O,L,t) (a name for a part's height, not a law of the domain);
%         reach_blocker(K,S,B,t), as in checks.lp: object B, not moved, at side S's level on
%         side S of the cell the move at t reaches; the constraint of a raised blocker
%         (tested equal to seeplan.world.checks.move_checks with the rest of checks.lp)

#program base.
#defined near_at/3. #defined on_side/3. #defined side_level/2. #defined next_level/3. #defined always/3.
#defined blocks_raised/3.
#external blocks_raised(Rb,Ro,S) : always(Rb,Ro,S), not settled.
#external blocks_raised(Rb,Ro,S) : open_basis(blocks_raised(Rb,Ro,S)).  % settled, still open (checks.lp)
#external passes_raised(Rb,Ro,S) : always(Rb,Ro,S), not settled.  % INT's knowledge: never read, a raised basis is never open
#external passes_raised(Rb,Ro,S) : open_basis(blocks_raised(Rb,Ro,S)).
#defined open_basis/1.
% A part's level (seeplan.world.reach.level_of): 0 on a cell, else one up from the part under it,
% by that part's orientation.
level(O,0,0) :- is_at(O,C,0), cell(C).
level(O,L2,0) :- is_at(O,P,0), object(P), level(P,L,0), ori_is(P,R,0), next_level(L,R,L2).

#program step(t).
% Only the moved part's level changes (nothing is on it): that of where it goes.
dest_level(0,t) :- dest(C,t), cell(C).
dest_level(L2,t) :- dest(P,t), object(P), level(P,L,t-1), ori_is(P,R,t-1), next_level(L,R,L2).
level(O,L,t) :- level(O,L,t-1), not moved(O,t).
level(O,L,t) :- moved(O,t), dest_level(L,t).

% The cells once per side whatever the level (near_at names the side on the table, S0), then
% each blocker at the side of its level (on_side(S0,L,S): S0 at level L is S, when S matters).
side_cell_at(pick,S0,Cb,t) :- reach_parts, pick_cell(C,t), near_at(S0,Cb,C).
side_cell_at(dest,S0,Cb,t) :- reach_parts, dest_cell(C,t), near_at(S0,Cb,C).
near_blocker(K,S0,B,t) :- side_cell_at(K,S0,Cb,t), tcell(B,Cb,t-1), not moved(B,t).
reach_blocker(K,S,B,t) :- near_blocker(K,S0,B,t), level(B,L,t-1), on_side(S0,L,S).

% nonexecutable move(obj,loc,orient) if is_below(Cb,B) & ori_is(B)=Rb & is_below(C,obj) & ori_is(obj)=Ro
%     where reach_blocked_ext(B,Cb,Rb,obj,C,Ro), B raised (a side with a level): decided by the
%     orientations alone (blocks_raised/3), one atom per side and blocker's orientation, not per pair
raised_reach(K,S,Rb,t) :- reach_blocker(K,S,B,t), ori_is(B,Rb,t-1), side_level(S,L), L > 0.
:- raised_reach(K,S,Rb,t), part(K,_,Ro,t), always(Rb,Ro,S), blocks_raised(Rb,Ro,S).
