% checks.lp -- the feasibility checks of the external predicates.
%
% Input : externals unstackable/4, blocks/2 (the rule's reach) or, with
%         reach_parts, blocks/5, and, with towers, overload/5
%         (assigned by the strategy; false by default, i.e. the check passes),
%         or, with the fact settled, those that fail as facts (and with open_basis/1,
%         the externals of the bases still open),
%         in_front/2, moved/2, dest/2, rot/2, tcell/3, dest_cell/2, ori_is/3,
%         is_at/3, below/3; facts towers and max_load/1 when the stability
%         relation judges whole towers; reach_parts, side/1 and near(S,Cb,C)
%         (Cb is C's neighbour on side S) when a measured reach relation
%         decides reach checks, with may_block(Rb,Ro,S): some part lying Rb on
%         side S blocks some part lying Ro in the hand (a reach of any other
%         pattern passes whatever the shapes, and has no external)
%         (seeplan.planning.facts.tower_facts)
% Output: the checks of seeplan.world.checks.move_checks, tested equal to it
%         (seeplan.planning.decode.decode_checks reads them off a model):
%         onto(L,Rp,t)       the move at t goes onto object L lying Rp: with
%                            moved(O,t) and rot(R,t), it needs
%                            unstackable_ext(O,R,L,Rp)
%         front(K,Cb,C,t)    the move at t reaches table cell C, behind Cb; K is
%                            pick (the moved object's cell) or dest (the
%                            destination's)
%         blocker(B,Cb,t)    object B, not moved, stands at Cb in front of a
%                            reached cell: with ori_is(B,Rb,t-1), the move needs
%                            reach_blocked_ext(B,Cb,Rb,X,C,_) for each such front
%                            (X the moved object or the destination)
%         reach_blocker(K,S,B,t)  with reach_parts: object B, not moved, lies
%                            on side S of the cell the move at t reaches (K as
%                            for front); with ori_is(B,Rb,t-1), tcell(B,Cb,t-1)
%                            and part(K,O,Ro,t), the move needs
%                            reach_blocked_ext(B,Cb,Rb,X,C,Ro)
%         rests(X,R,Y,Ry,t)  with towers: the move at t puts one more object
%                            on X's column; X lies R on Y lying Ry (Y, Ry
%                            both 0: on the table)
%         bears(X,K,t)       ... and X would then bear K objects (at most
%                            max_load): the move needs overload_ext(X,R,Y,Ry,K)
% A check is the conjunction of these atoms, never one atom of its own: the
% ground program grows with objects x locations per step, not with their
% product (one action per step fixes O and R, and a reached cell's blockers
% do not depend on which object reaches it).
%
% reach_blocked_ext(B,Cb,Rb,O,C,R) = in_front(Cb,C) & blocks(B,Rb): in_front is
% grid geometry (free knowledge); blocks(B,Rb) needs B's shape from perception.
% INT's knowledge.lp and the bound's bound.lp read the same atoms.

#program base.
% With the fact settled, every check was decided before grounding: the bases that fail are facts
% beside it and no check external is declared, so a check that passes grounds no constraint
% (seeplan.planning.planner.Planner's settled).
#defined settled/0.
#external unstackable(O,R,P,Rp) : object(O), object(P), O != P, orient(R), orient(Rp), not settled.
#external blocks(B,R) : object(B), orient(R), not settled.
#external blocks(B,Rb,O,Ro,S) : reach_parts, object(B), object(O), B != O, may_block(Rb,Ro,S), not settled.
#defined reach_parts/0. #defined side/1. #defined near/3. #defined may_block/3.
#defined unstackable/4. #defined blocks/2. #defined blocks/5. #defined overload/5.
load(1..K) :- max_load(K).
#external overload(X,R,Y,Ry,K) : towers, object(X), object(Y), X != Y, orient(R), orient(Ry), load(K), not settled.
#external overload(X,R,0,0,K) : towers, object(X), orient(R), load(K), not settled.
% With settled and open_basis/1 (INT's planner, seeplan.planning.knowing, settles what its knowledge
% decided when it was built): the bases still open keep their externals, the failing ones are facts,
% and a basis decided to pass is neither, so its checks ground nothing.
#defined open_basis/1.
#external unstackable(O,R,P,Rp) : open_basis(unstackable(O,R,P,Rp)).
#external blocks(B,R) : open_basis(blocks(B,R)).
#external blocks(B,Rb,O,Ro,S) : open_basis(blocks(B,Rb,O,Ro,S)).
#external overload(X,R,Y,Ry,K) : open_basis(overload(X,R,Y,Ry,K)).

#program step(t).

% A stack of object O lying R onto object L lying Rp needs a stability check.
carry(O,R,t) :- moved(O,t), rot(R,t).
onto(L,Rp,t) :- dest(L,t), object(L), ori_is(L,Rp,t-1).

% Reaching the moved object at its table cell Co, and the destination at its
% table cell Cd (the cell itself, or the cell under the object placed upon).
pick_cell(C,t) :- moved(O,t), tcell(O,C,t-1).
front(pick,Cb,C,t) :- pick_cell(C,t), in_front(Cb,C).
front(dest,Cb,C,t) :- dest_cell(C,t), in_front(Cb,C).
front_cell(Cb,t) :- front(_,Cb,_,t).
% Every other object B whose table cell is in front of a reached cell must be
% checked.  (B is not the moved object: one move per step, so "not moved(B,t)".)
blocker(B,Cb,t) :- front_cell(Cb,t), tcell(B,Cb,t-1), not moved(B,t), not reach_parts.

% nonexecutable move(obj,obj',orient) if ori_is(obj')=orient'
%     where unstackable_ext(obj,orient,obj',orient')
:- carry(O,R,t), onto(L,Rp,t), unstackable(O,R,L,Rp).

% nonexecutable move(obj,loc,orient) if is_below(Cb,B) & ori_is(B)=Rb & is_below(C,obj)
%     where reach_blocked_ext(B,Cb,Rb,obj,C,_)     (and likewise for the destination)
:- blocker(B,_,t), ori_is(B,Rb,t-1), blocks(B,Rb).

% With a measured reach relation, the part in the hand decides with the
% blocker: picked, the moved object as it lies; placed, as the move lays it;
% on every side the relation keeps.
part(pick,O,R,t) :- reach_parts, moved(O,t), ori_is(O,R,t-1).
part(dest,O,R,t) :- reach_parts, moved(O,t), rot(R,t).
side_cell(pick,S,Cb,t) :- reach_parts, pick_cell(C,t), near(S,Cb,C).
side_cell(dest,S,Cb,t) :- reach_parts, dest_cell(C,t), near(S,Cb,C).
% (B's cell is not kept: one atom per blocker, side and step; one per cell too made the ground
% program a third larger, 179 000 atoms against 133 000 on rearrange-k8; decode reads the cell off tcell)
reach_blocker(K,S,B,t) :- side_cell(K,S,Cb,t), tcell(B,Cb,t-1), not moved(B,t).

% nonexecutable move(obj,loc,orient) if is_below(Cb,B) & ori_is(B)=Rb & is_below(C,obj) & ori_is(obj)=Ro
%     where reach_blocked_ext(B,Cb,Rb,obj,C,Ro)   (Cb the side S of C; and likewise placing at the
%     destination, with the orientation the move gives obj)
:- reach_blocker(K,S,B,t), ori_is(B,Rb,t-1), part(K,O,Ro,t), may_block(Rb,Ro,S), blocks(B,Rb,O,Ro,S).

% A tower is judged whole (only with towers): the object placed onto L adds
% one to the load of L and of every object under L.
loaded(L,t) :- towers, dest(L,t), object(L).
loaded(X,t) :- towers, dest(L,t), below(X,L,t-1).
rests(X,R,Y,Ry,t) :- loaded(X,t), ori_is(X,R,t-1), is_at(X,Y,t-1), object(Y), ori_is(Y,Ry,t-1).
rests(X,R,0,0,t) :- loaded(X,t), ori_is(X,R,t-1), is_at(X,C,t-1), cell(C).
load_above(X,N,t) :- loaded(X,t), N = #count { O : below(X,O,t-1) }.
bears(X,N+1,t) :- load_above(X,N,t), max_load(M), N < M.
bears(X,M,t) :- load_above(X,N,t), max_load(M), N >= M.

% nonexecutable move(obj,loc,orient) if is_below(X,loc) & ori_is(X)=R & is_at(X)=Y & ori_is(Y)=Ry
%     where overload_ext(X,R,Y,Ry,K), K the objects X would bear
:- rests(X,R,Y,Ry,t), bears(X,K,t), overload(X,R,Y,Ry,K).
